"""The fire model's fast paths give the plain formulas' numbers bit for bit (issue #15: speed work
must not change a fire): FFT convolution by rows and columns, McCaffrey on the positive cells,
the bead's Newton steps in place."""
from __future__ import annotations

import math

import numpy as np
import scipy.fft as sfft

from simulation.fire import model
from simulation.fire.model import FireParams


def _bits(a) -> np.ndarray:
    a = np.ascontiguousarray(a)
    return a.view(np.uint32 if a.dtype == np.float32 else np.uint64)


def _plain_conv(conv: model._Conv, fields, i: int) -> np.ndarray:
    """What the convolution computed before: irfft2 of sum hat * rfft2(field padded)."""
    ny, nx = conv.shape
    spectra = []
    for f in fields:
        buf = np.zeros(conv.size, np.float32)
        buf[:ny, :nx] = f
        spectra.append(sfft.rfft2(buf))
    acc = sum(h * s for h, s in zip(conv.hats[i], spectra))
    return sfft.irfft2(acc, s=conv.size)[:ny, :nx]


def _sparse_field(rng, shape, rows) -> np.ndarray:
    f = np.zeros(shape, np.float32)
    r0, r1 = rows
    f[r0:r1] = (rng.uniform(0, 1000, (r1 - r0, shape[1])) * (rng.random((r1 - r0, shape[1])) < 0.2)).astype(np.float32)
    return f


def test_convolution_matches_rfft2():
    p = FireParams()
    rng = np.random.default_rng(3)
    shape = (60, 48)
    plume = model.plume_kernel(p)
    conv = model._Conv(shape, [[plume, plume], [model.radiation_kernel(p, 1.5)[90:111, 90:111],
                                                  model.radiation_kernel(p, 0.35)[90:111, 90:111]]])
    zero = np.zeros(shape, np.float32)
    a, b = _sparse_field(rng, shape, (10, 31)), _sparse_field(rng, shape, (0, 60))
    c = _sparse_field(rng, shape, (59, 60))
    for fields in ((a, b), (a, c), (zero, c), (zero, zero), (b, b), (b, b)):  # reuse, one changed, zeros
        outs = conv(fields, (0, 1))
        for i, out in enumerate(outs):
            want = _plain_conv(conv, fields, i)
            # bit for bit (a zero's sign aside: the plain sum starts from +0, nothing reads it)
            assert out.dtype == want.dtype and np.array_equal(out, want), i
            assert np.array_equal(_bits(out)[out != 0], _bits(want)[want != 0]), i
            assert not out.flags.writeable
    assert conv.unchanged  # the last call repeated the one before


def _plain_mccaffrey(q_kw, z, ambient_c):
    Ta = ambient_c + model.K0
    q = np.maximum(q_kw, 1e-12)
    X = z / q**0.4
    c = 0.9 * math.sqrt(2 * model.G)
    out = np.where(X < 0.08, (6.8 / c) ** 2 * Ta, np.where(X < 0.2, (1.9 / c) ** 2 * Ta / X,
                                                            (1.1 / c) ** 2 * Ta * X ** (-5.0 / 3.0)))
    return np.where(q_kw > 0, out, 0.0)


def test_mccaffrey_matches_formula():
    rng = np.random.default_rng(4)
    q = (10.0 ** rng.uniform(-9, 4, (50, 40)) * rng.choice([-1, 0, 1], (50, 40))).astype(np.float32)
    got, want = model.mccaffrey_excess(q, 0.3, 20.0), _plain_mccaffrey(q, 0.3, 20.0)
    assert got.dtype == want.dtype and np.array_equal(_bits(got), _bits(want))


def _plain_bead(gas_c, q_rad, p):
    Tg = (gas_c + model.K0).astype(np.float32)
    Ta = p.ambient_c + model.K0
    a = np.float32(p.tc_emissivity * model.STEFAN_BOLTZMANN_KW)
    h = np.float32(p.tc_h)
    rhs = np.float32(p.tc_emissivity) * q_rad + h * Tg + a * np.float32(Ta) ** 4
    Tb = Tg + np.float32(p.tc_emissivity / p.tc_h) * q_rad
    for _ in range(5):
        Tb2 = Tb * Tb
        Tb = Tb - (h * Tb + a * Tb2 * Tb2 - rhs) / (h + 4 * a * Tb2 * Tb)
    return np.maximum(Tb - model.K0, p.ambient_c)


def test_bead_matches_formula():
    p = FireParams()
    rng = np.random.default_rng(5)
    gas = (20.0 + rng.exponential(50.0, (50, 40)) * (rng.random((50, 40)) < 0.5)).astype(np.float32)
    q_rad = (rng.exponential(2.0, (50, 40)) * (rng.random((50, 40)) < 0.9)).astype(np.float32)
    got, want = model.bead_temperature(gas, q_rad, p), _plain_bead(gas, q_rad, p)
    assert got.dtype == want.dtype and np.array_equal(_bits(got), _bits(want))
