"""The fire physics: a cellular heat-balance fire on a 2D grid and the sensor temperature it makes.

Units: m, s, kg, kW, degC (K for differences). Grid: square cells of ``FireParams.cell`` m over
the arena, cell (i, j) centred at origin + ((i + 0.5) cell, (j + 0.5) cell); arrays are (ny, nx).

Model (one time step ``dt``):

1. Fuel. Every cell has a dry fuel load w (kg/m2): the fuel beds carry ``bed_load`` (light
   logging slash, Anderson 1982 fuel model 11: 11.5 t/acre = 2.6 kg/m2 ... model 12: 7.8 kg/m2),
   the ground between them ``ground_load`` (short to tall grass, Anderson models 1 and 3:
   0.17 and 0.68 kg/m2), lognormally heterogeneous with bare patches (bare soil, gravel), and
   obstacles carry none. Heterogeneity is a smoothed Gaussian random field drawn from a numpy
   Generator seeded by (environment hash, seed).
2. Burning. An ignited cell burns with constant mass loss rate w / t_res for its residence time
   t_res (flaming residence, Anderson 1969: t_res ~ 384 / sigma min), releasing the heat release
   rate per unit area q'' = dH_c w / t_res (kW/m2), dH_c = 15 MJ/kg (effective heat of
   combustion of wood and grass, SFPE handbook), then it is burnt out for good.
3. Spread by heat, not by chance. An unburnt cell receives the heat flux (kW/m2)
   q_in = sum over burning cells of q''_i A [chi_r h / (4 pi d^3)]  (point-source radiation onto
   a horizontal fuel bed from a flame centroid at height h, d^2 = r^2 + h^2; chi_r = 0.3, the
   radiative fraction of wood and grass flames, Tewarson in the SFPE handbook)
   + phi_c q''_j for each adjacent burning cell j (flame contact / convective heating of the
   next cell, fraction phi_c of its heat release; diagonal neighbours weighted 1/sqrt 2).
   It stores preheat energy e (kJ/m2): de/dt = q_in - h_loss (T_ig - T_a) e / E_ig, and ignites
   when e reaches E_ig = eps w Q_ig (Rothermel 1972: Q_ig = 250 + 1116 M_f kJ/kg heat of
   preignition, eps = exp(-138 / sigma) effective heating number). The loss term gives a
   critical flux h_loss (T_ig - T_a) (about 10 kW/m2, the critical heat flux for piloted ignition
   of wood, Babrauskas, Ignition Handbook) below which nothing ignites: fuel breaks wider than
   the flames' reach stop the fire, and the front speed is Rothermel's R = flux / (eps w Q_ig).
   Wind U (m/s) tilts the flames: the radiating centroid shifts downwind by ``tilt_s * U`` m and
   contact heating of a downwind neighbour scales by exp(wind_contact_gain U cos(angle)).
4. Sensor temperature at z_s = 0.3 m, as a thermocouple bead would read it (the FDS
   THERMOCOUPLE device, FDS User Guide): gas temperature from McCaffrey's (1979) flame/plume
   correlation on the local heat release Q_loc (kW, the burning area within ``plume_radius`` m):
   dT = (kappa / (0.9 sqrt(2 g)))^2 (z/Q^0.4)^(2 eta - 1) T_a, with (kappa, eta) = (6.8, 1/2) in
   the continuous flame (z/Q^0.4 < 0.08 m/kW^0.4), (1.9, 0) intermittent (< 0.2) and
   (1.1, -1/3) in the plume; plus the radiant flux from all flames onto the bead (point sources,
   sphere target: chi_r Q / (4 pi d^2)). The bead's steady balance
   h_tc (T_b - T_g) + eps_tc sigma (T_b^4 - T_a^4) = alpha_tc q_rad is solved by Newton's method,
   and the reading follows it with the bead's first-order lag tau_tc (s).
5. Ignition: the fire always starts at the ignition point (the arena's centre) and takes hold.
   At t = 0 a burner lights every cell whose centre lies within ``ignition_radius`` m of the
   point, and the cell that contains it (their fuel raised to at least ``ground_load``; obstacle
   cells excepted). The fire has taken hold when some cell still flames at ``hold_time`` s (or
   at the end of a shorter run; a fire that is out stays out). Whether a small fire lives is
   decided by the fuel texture around it: in a sparse, patchy stretch of ground fuel it goes
   out within a minute, as a real one would. That texture (the random field of point 1) is the
   one part of the fuel the environment does not fix, so it is drawn again until the fire takes
   hold: draw k is the k-th fuel map drawn from the fire's Generator (k = 0, 1, ...), and the
   first draw whose fire takes hold is the fire. Fuel beds, obstacles, the burner and the
   physics stay as they are, and a fire that takes hold on draw 0 is untouched by the rule.
   No fuel under the burner, or ``hold_draws`` draws in a row whose fire dies: ValueError.
   Why not a bigger burner: none of a reasonable size suffices, and it changes every fire that
   did take hold. With seed 0 and 0.5 m cells, 28 of environments 0..199 go out on draw 0
   (burner in sparse grass, up to 15 m from the nearest bed); a 3 m burner disc still lets 3
   go out and multiplies the burnt area at 400 s of the paper's environments 0..9 by 1.2 to 15,
   while this rule lights all 200 (at most 3 redraws) and leaves 0..9 exactly as they were.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft
from scipy import ndimage

STEFAN_BOLTZMANN_KW = 5.670374e-11  # kW / (m2 K4)
G = 9.81  # m/s2
K0 = 273.15
#: Version of the fire's numbers: bump it by hand with any change that alters a field this module
#: (or ``field.static_field``) computes. The fire cache is keyed on it, not on the source text, so
#: a change of comments or layout reuses cached fires; ``tests/simulation/test_fire_cache.py``
#: fails when a small fixed environment's field stops matching the digest recorded for it.
FIRE_MODEL_VERSION = 2
#: Salt mixed into the fire's random stream so it differs from every other stream of the project.
FIRE_SEED_SALT = 0xF1BE_5EED
#: Stored temperatures are uint16 codes of the excess over ambient in steps of this many K
#: (0.0625 K: far finer than the 70 degC threshold needs; ceiling 4095 K).
TEMP_CODE_K = 1.0 / 16.0


def encode_excess(excess, inplace: bool = False) -> np.ndarray:
    """Excess temperatures (K, >= 0) -> uint16 codes of TEMP_CODE_K; ``inplace``: ``excess``
    (a float array) is used as the scratch space (same numbers, fewer temporary arrays)."""
    if not inplace:
        return np.rint(np.clip(excess, 0.0, 65535 * TEMP_CODE_K) / TEMP_CODE_K).astype(np.uint16)
    np.clip(excess, 0.0, 65535 * TEMP_CODE_K, out=excess)
    excess /= TEMP_CODE_K
    return np.rint(excess, out=excess).astype(np.uint16)


@dataclass(frozen=True)
class FireParams:
    """Every parameter of the fire model (units in the names or comments; sources in model.py)."""

    # grid and time
    cell: float = 0.5  # m, cell side
    duration: float = 3000.0  # s, simulated time (the paper's 50 min)
    dt: float = 2.0  # s, spread step (front moves <= 0.2 m per step)
    frame_interval: float = 2.0  # s, between stored temperature frames
    # ambient and fuel
    ambient_c: float = 20.0  # degC
    bed_load: float = 4.0  # kg/m2, fuel beds (Anderson fuel models 11..12, logging slash)
    ground_load: float = 0.5  # kg/m2, mean ground fuel (between Anderson models 1 and 3, grass)
    ground_cv: float = 0.5  # lognormal sigma of the ground load (-)
    ground_bare_fraction: float = 0.15  # fraction of ground cells that are bare (no fuel)
    heterogeneity_scale: float = 1.5  # m, correlation length of the fuel random field
    bed_cv: float = 0.15  # lognormal sigma of the bed load (-)
    min_load: float = 0.05  # kg/m2, below this a cell cannot sustain flaming
    heat_of_combustion: float = 15000.0  # kJ/kg, effective (SFPE handbook, wood)
    bed_residence: float = 300.0  # s, flaming residence time of the beds (10-h fuel, sigma ~ 109/ft)
    ground_residence: float = 60.0  # s, flaming residence time of the ground fuel (litter and grass)
    moisture: float = 0.08  # -, fuel moisture content (dry basis)
    bed_heating_number: float = 0.12  # -, eps of the fine (1-h) part times its share of the load
    # (Anderson model 11: 0.34 of 2.6 kg/m2 is 1-h fuel, eps = exp(-138/1500) = 0.91 -> ~0.12)
    ground_heating_number: float = 0.96  # -, eps = exp(-138/3500) for grass (Rothermel 1972)
    ignition_temp_c: float = 300.0  # degC, piloted ignition temperature of wood (Babrauskas)
    critical_flux: float = 10.0  # kW/m2, critical heat flux for piloted ignition (Babrauskas)
    # heat transfer to unburnt fuel
    radiative_fraction: float = 0.3  # -, chi_r (Tewarson, SFPE handbook)
    bed_flame_height: float = 1.5  # m, radiating centroid: half of Byram's flame length
    # L = 0.0775 I^0.46 (I = dH w R ~ 3 MW/m in the beds -> L ~ 3 m)
    ground_flame_height: float = 0.35  # m, same for the ground fuel (I ~ 0.1 MW/m -> L ~ 0.7 m)
    bed_contact_fraction: float = 0.02  # -, phi_c of bed flames (share of q'' heating a neighbour)
    ground_contact_fraction: float = 0.03  # -, phi_c of ground flames
    spread_reach: float = 12.0  # m, radius of the radiation kernel for spread
    # ignition source
    ignition_radius: float = 1.0  # m, burner disc ignited at t = 0 (fuel set to >= ground_load)
    hold_time: float = 800.0  # s, the fire must still flame then (twice the robot's 400 s start)
    hold_draws: int = 20  # fuel maps drawn at most until one's fire takes hold (point 5)
    # wind
    wind: tuple[float, float] = (0.0, 0.0)  # m/s, (east, north)
    tilt_s: float = 0.5  # s, downwind shift of the flame centroid per m/s of wind (m per m/s)
    wind_contact_gain: float = 0.5  # s/m, contact heating gain exp(gain U cos)
    # sensor (thermocouple at 0.3 m)
    sensor_height: float = 0.3  # m
    plume_radius: float = 1.0  # m, radius of the area whose heat release feeds the local flame
    radiation_reach: float = 50.0  # m, radius of the radiation kernel to sensors (tapered from 80 %)
    tc_h: float = 0.15  # kW/(m2 K), bead convective coefficient (1 mm bead, ~1.5 m/s flow)
    tc_emissivity: float = 0.85  # -, bead emissivity = absorptivity (FDS default 0.85)
    tc_tau: float = 5.0  # s, bead time constant (1 mm bead, rho c d / (6 h))
    ceiling_c: float = 1200.0  # degC, physical ceiling (no flame in open air is hotter)
    store_floor_k: float = 0.02  # K, once every reading is within this of ambient, frames stay ambient
    # where the fire comes from: "" = this model; "fds:PATH" = FDS output (a folder or its
    # _devc.csv), resampled onto this grid (cell) and frame times (frame_interval)
    source: str = ""
    # the fire's own random stream (fuel texture and its redraws): SeedSequence(salt, env, seed)
    seed: int = 0

    def __post_init__(self):
        positive = ("cell", "duration", "dt", "frame_interval", "heat_of_combustion", "bed_residence",
                    "ground_residence", "critical_flux", "bed_flame_height", "ground_flame_height", "spread_reach",
                    "plume_radius", "radiation_reach", "tc_h", "tc_tau", "sensor_height", "heterogeneity_scale",
                    "hold_time")
        for k in positive:
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"fire.{k}: must be a positive number, got {v!r}")
        for k in ("bed_load", "ground_load", "ground_cv", "bed_cv", "min_load", "moisture", "tilt_s",
                  "wind_contact_gain", "ignition_radius", "store_floor_k", "bed_contact_fraction",
                  "ground_contact_fraction"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"fire.{k}: must be a non-negative number, got {v!r}")
        for k in ("ground_bare_fraction", "radiative_fraction", "bed_heating_number", "ground_heating_number",
                  "tc_emissivity"):
            if not 0 <= getattr(self, k) <= 1:
                raise ValueError(f"fire.{k}: must lie in [0, 1], got {getattr(self, k)!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"fire.seed: must be an integer >= 0, got {self.seed!r}")
        if isinstance(self.hold_draws, bool) or not isinstance(self.hold_draws, int) or self.hold_draws < 1:
            raise ValueError(f"fire.hold_draws: must be a positive integer, got {self.hold_draws!r}")
        if not self.ignition_temp_c > self.ambient_c:
            raise ValueError("fire.ignition_temp_c: must exceed ambient_c")
        if not self.ceiling_c > self.ambient_c:
            raise ValueError("fire.ceiling_c: must exceed ambient_c")
        if len(self.wind) != 2 or not all(math.isfinite(w) for w in self.wind):
            raise ValueError(f"fire.wind: expected (east, north) m/s, got {self.wind!r}")
        if not isinstance(self.source, str) or (self.source and not (
                self.source.startswith("fds:") and self.source[len("fds:"):].strip())):
            raise ValueError(f"fire.source: expected '' (the built-in model) or 'fds:PATH', got {self.source!r}")
        for a, b in (("frame_interval", "dt"), ("duration", "frame_interval")):
            n = getattr(self, a) / getattr(self, b)
            if abs(n - round(n)) > 1e-9 * max(1.0, n) or round(n) < 1:
                raise ValueError(f"fire.{a}: must be a whole multiple of fire.{b} ({getattr(self, b)} s)")

    def to_dict(self) -> dict:
        """The parameters as a plain dict; ``source`` only when set, so the built-in model's
        dict (and the cache key made from it) is what it was before ``source`` existed."""
        d = dataclasses.asdict(self)
        d["wind"] = list(self.wind)
        if not d["source"]:
            del d["source"]
        del d["seed"]  # keyed on its own (``simulation.fire.field.cache_key``)
        return d


# ---------------------------------------------------------------------------------------------
# grid and fuel


def grid_shape(bounds, cell: float) -> tuple[int, int]:
    """(ny, nx) of the grid covering ``bounds`` with square cells of side ``cell`` m."""
    x0, y0, x1, y1 = bounds
    return (max(1, int(math.ceil((y1 - y0) / cell - 1e-9))), max(1, int(math.ceil((x1 - x0) / cell - 1e-9))))


def cell_centres(bounds, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """(X, Y) arrays (ny, nx) of cell-centre coordinates (m)."""
    ny, nx = grid_shape(bounds, cell)
    xs = bounds[0] + (np.arange(nx) + 0.5) * cell
    ys = bounds[1] + (np.arange(ny) + 0.5) * cell
    return np.meshgrid(xs, ys)


def rect_mask(rect_bounds, X, Y) -> np.ndarray:
    """Cells whose centre lies inside (xmin, ymin, xmax, ymax)."""
    x0, y0, x1, y1 = rect_bounds
    return (X >= x0) & (X <= x1) & (Y >= y0) & (Y <= y1)


def env_digest(env) -> str:
    """Stable SHA-256 hex digest of an environment's data."""
    return hashlib.sha256(json.dumps(env.to_dict(), sort_keys=True).encode()).hexdigest()


def fire_rng(env, seed: int | np.random.Generator) -> np.random.Generator:
    """The fire's Generator: from a SeedSequence of (salt, environment digest, seed)."""
    if isinstance(seed, np.random.Generator):
        return seed
    words = [FIRE_SEED_SALT, int(env_digest(env)[:16], 16), int(seed)]
    return np.random.default_rng(np.random.SeedSequence(words))


def _smooth_field(rng, shape, scale_cells: float) -> np.ndarray:
    """Zero-mean, unit-variance Gaussian random field with correlation length ``scale_cells``."""
    z = ndimage.gaussian_filter(rng.standard_normal(shape), scale_cells, mode="wrap")
    return (z - z.mean()) / max(z.std(), 1e-12)


@dataclass
class FuelMap:
    """Fuel per cell: load (kg/m2), residence (s), heating number (-); bed and obstacle masks."""

    load: np.ndarray
    residence: np.ndarray
    heating: np.ndarray
    bed: np.ndarray
    obstacle: np.ndarray


def burner_mask(env, p: FireParams, X, Y) -> np.ndarray:
    """The burner (point 5): cells centred within ignition_radius of the ignition point, and the
    cell containing it (so a grid coarser than the burner still has one)."""
    ix, iy = env.ignition
    burner = (X - ix) ** 2 + (Y - iy) ** 2 <= p.ignition_radius**2
    ny, nx = burner.shape
    j = min(max(math.floor((ix - env.bounds[0]) / p.cell), 0), nx - 1)
    i = min(max(math.floor((iy - env.bounds[1]) / p.cell), 0), ny - 1)
    burner[i, j] = True
    return burner


def fuel_map(env, p: FireParams, rng: np.random.Generator) -> FuelMap:
    """Fuel load and properties on the grid (see the module docstring, point 1)."""
    X, Y = cell_centres(env.bounds, p.cell)
    shape = X.shape
    scale = p.heterogeneity_scale / p.cell
    zg = _smooth_field(rng, shape, scale)
    zb = _smooth_field(rng, shape, scale)
    ground = p.ground_load * np.exp(p.ground_cv * zg - 0.5 * p.ground_cv**2)
    bare = zg < np.quantile(zg, p.ground_bare_fraction) if p.ground_bare_fraction > 0 else np.zeros(shape, bool)
    ground[bare] = 0.0
    bed = np.zeros(shape, bool)
    for r in env.fuel_beds:
        bed |= rect_mask(r.bounds, X, Y)
    load = np.where(bed, p.bed_load * np.exp(p.bed_cv * zb - 0.5 * p.bed_cv**2), ground)
    obstacle = np.zeros(shape, bool)
    for o in env.obstacles:
        obstacle |= rect_mask(o.bounds, X, Y)
    load[obstacle] = 0.0
    burner = burner_mask(env, p, X, Y) & ~obstacle
    load[burner] = np.maximum(load[burner], p.ground_load)
    load[load < p.min_load] = 0.0
    residence = np.where(bed, p.bed_residence, p.ground_residence)
    heating = np.where(bed, p.bed_heating_number, p.ground_heating_number)
    return FuelMap(load, residence, heating, bed, obstacle)


# ---------------------------------------------------------------------------------------------
# kernels


def _offsets(radius_cells: int, cell: float):
    r = np.arange(-radius_cells, radius_cells + 1) * cell
    return np.meshgrid(r, r)  # DX, DY (m), centre at [R, R]


def spread_kernel(p: FireParams, flame_height: float, contact_fraction: float) -> np.ndarray:
    """Flux (kW/m2) on a cell per kW/m2 of heat release in a burning cell at each offset."""
    R = int(math.ceil(p.spread_reach / p.cell))
    DX, DY = _offsets(R, p.cell)
    wx, wy = p.wind
    ox, oy = p.tilt_s * wx, p.tilt_s * wy  # flame centroid shifted downwind (m)
    # offset (dx, dy) = receiver - source; source centroid at source + o
    d2 = (DX - ox) ** 2 + (DY - oy) ** 2 + flame_height**2
    k = p.radiative_fraction * flame_height / (4 * math.pi * d2**1.5) * p.cell**2
    k[(DX**2 + DY**2) > p.spread_reach**2] = 0.0
    k[R, R] = 0.0  # a cell does not preheat itself (it is burning)
    U = math.hypot(wx, wy)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di == dj == 0:
                continue
            dist = math.hypot(di, dj)
            cosang = (dj * wx + di * wy) / (dist * U) if U > 0 else 0.0
            k[R + di, R + dj] += contact_fraction / dist * math.exp(p.wind_contact_gain * U * cosang)
    return k


def plume_kernel(p: FireParams) -> np.ndarray:
    """Local heat release Q_loc (kW) per kW/m2 at each offset: cell areas within plume_radius."""
    R = int(math.ceil(p.plume_radius / p.cell))
    DX, DY = _offsets(R, p.cell)
    wx, wy = p.wind
    inside = (DX - p.tilt_s * wx) ** 2 + (DY - p.tilt_s * wy) ** 2 <= p.plume_radius**2 + 1e-9
    return inside * p.cell**2


def radiation_kernel(p: FireParams, flame_height: float) -> np.ndarray:
    """Radiant flux (kW/m2) on a bead at sensor height per kW/m2 of heat release at each offset.

    Point source chi_r Q / (4 pi d^2) onto a sphere; d^2 = r^2 + (h - z_s)^2 + (cell/2)^2 (the
    last term spreads a cell's flame over its area). Tapered to 0 between 80 % and 100 % of
    ``radiation_reach`` so the truncation leaves no edge in the field.
    """
    R = int(math.ceil(p.radiation_reach / p.cell))
    DX, DY = _offsets(R, p.cell)
    wx, wy = p.wind
    r2 = (DX - p.tilt_s * wx) ** 2 + (DY - p.tilt_s * wy) ** 2
    dz = flame_height - p.sensor_height
    k = p.radiative_fraction * p.cell**2 / (4 * math.pi * (r2 + dz**2 + (p.cell / 2) ** 2))
    r = np.sqrt(DX**2 + DY**2) / p.radiation_reach
    taper = np.clip((1.0 - r) / 0.2, 0.0, 1.0)
    return k * taper


class _Conv:
    """Sums of linear 2D convolutions of (ny, nx) fields with fixed kernels, by real FFT.

    ``kernels[i][j]`` is applied to input field j to make output i: out_i = sum_j k_ij * f_j.
    The kernels' spectra are computed once. A 2D real FFT is a real FFT of every row, then a
    complex FFT of every column (the inverse: columns, then rows), so the rows that are zero
    in the padded input (outside the fields' band of nonzero rows) and those of the output
    that are cut away are skipped: the same numbers as ``irfft2(sum hat * rfft2(padded))`` bit
    for bit, at about half the work. An all-zero field adds nothing and is skipped.
    """

    def __init__(self, shape, kernels):
        ny, nx = shape
        pad = max(k.shape[0] // 2 for row in kernels for k in row)
        self.shape = shape
        self.size = (sfft.next_fast_len(ny + 2 * pad, real=True), sfft.next_fast_len(nx + 2 * pad, real=True))
        self.hats = [[self._hat(k) for k in row] for row in kernels]
        # the 1 / (number of points) of the inverse 2D FFT, as pocketfft applies it (float32)
        self._norm = np.float32(np.longdouble(1) / np.longdouble(self.size[0] * self.size[1]))
        self._fields: list = []  # the last call's input fields, their spectra and products
        self._spectra: list = []
        self._products: dict = {}
        self._res: dict = {}
        #: whether the last call's fields were those of the call before (its outputs reused)
        self.unchanged = False

    def _hat(self, k):
        R = k.shape[0] // 2
        buf = np.zeros(self.size, np.float32)
        buf[: k.shape[0], : k.shape[1]] = k
        return sfft.rfft2(np.roll(buf, (-R, -R), axis=(0, 1)))  # kernel centre at index (0, 0)

    def _spectrum(self, f):
        """rfft2 of ``f`` zero-padded to ``size`` (None if ``f`` is all zero)."""
        rows = np.flatnonzero(f.any(axis=1))
        if len(rows) == 0:
            return None
        r0, r1 = rows[0], rows[-1] + 1
        my, mx = self.size
        band = np.zeros((r1 - r0, mx), np.float32)
        band[:, : f.shape[1]] = f[r0:r1]
        half = np.zeros((my, mx // 2 + 1), np.complex64)
        half[r0:r1] = sfft.rfft(band, axis=1)
        return sfft.fft(half, axis=0, overwrite_x=True)

    def __call__(self, fields, outputs):
        """The outputs (read-only arrays) listed in ``outputs`` for these input ``fields``; a
        field equal to the last call's reuses its spectrum, and equal fields reuse the outputs.
        The fields are kept (not copied) for that comparison: do not modify them afterwards."""
        ny, nx = self.shape
        fields = [np.asarray(f, np.float32) for f in fields]
        same = [j < len(self._fields) and np.array_equal(f, self._fields[j]) for j, f in enumerate(fields)]
        self.unchanged = len(fields) == len(self._fields) and all(same)
        if not self.unchanged:
            for j, f in enumerate(fields):
                if same[j]:
                    continue
                if j < len(self._fields):
                    self._fields[j] = f
                    self._spectra[j] = self._spectrum(f)
                else:
                    self._fields.append(f)
                    self._spectra.append(self._spectrum(f))
                for key in [k for k in self._products if k[1] == j]:
                    del self._products[key]
            del self._fields[len(fields):], self._spectra[len(fields):]
            self._res = {}
        res = []
        for i in outputs:
            if i not in self._res:
                self._res[i] = self._output(i, len(fields))
            res.append(self._res[i])
        return res

    def _output(self, i, n_fields):
        ny, nx = self.shape
        acc = None
        for j in range(n_fields):
            s = self._spectra[j]
            if s is None:
                continue
            if (i, j) not in self._products:
                self._products[(i, j)] = self.hats[i][j] * s
            acc = self._products[(i, j)] if acc is None else acc + self._products[(i, j)]
        if acc is None:
            out = np.zeros(self.shape, np.float32)
        else:
            fresh = not any(acc is v for v in self._products.values())  # a sum, not a kept product
            cols = sfft.ifft(acc, axis=0, norm="forward", overwrite_x=fresh)
            out = sfft.irfft(cols[:ny], n=self.size[1], axis=1, norm="forward")[:, :nx] * self._norm
        out.flags.writeable = False
        return out


# ---------------------------------------------------------------------------------------------
# sensor temperature


def mccaffrey_excess(q_kw: np.ndarray, z: float, ambient_c: float) -> np.ndarray:
    """McCaffrey (1979) centreline excess gas temperature (K) at height z (m) over Q (kW);
    0 where Q <= 0 (evaluated only where Q > 0: elementwise, so the same numbers)."""
    q_kw = np.asarray(q_kw)
    Ta = ambient_c + K0
    on = np.flatnonzero(q_kw > 0)
    X = q_kw.reshape(-1).take(on)
    np.maximum(X, 1e-12, out=X)
    X **= 0.4
    np.divide(z, X, out=X)  # X = z / Q^0.4
    c = 0.9 * math.sqrt(2 * G)
    cont = (6.8 / c) ** 2 * Ta
    inter = (1.9 / c) ** 2 * Ta / X
    plume = X ** (-5.0 / 3.0)
    plume *= (1.1 / c) ** 2 * Ta
    vals = np.where(X < 0.08, cont, np.where(X < 0.2, inter, plume))
    out = np.zeros(q_kw.shape, vals.dtype)
    out.reshape(-1)[on] = vals
    return out


def bead_temperature(gas_c: np.ndarray, q_rad: np.ndarray, p: FireParams) -> np.ndarray:
    """Steady bead temperature (degC): h (Tb - Tg) + eps sigma (Tb^4 - Ta^4) = eps q_rad."""
    Tg = (gas_c + K0).astype(np.float32)
    Ta = p.ambient_c + K0
    a = np.float32(p.tc_emissivity * STEFAN_BOLTZMANN_KW)
    h = np.float32(p.tc_h)
    # in place, operation for operation as written out (IEEE + - * / commute): the same numbers
    rhs = np.float32(p.tc_emissivity) * q_rad  # eps q_rad + h Tg + a Ta^4
    rhs += h * Tg
    rhs += a * np.float32(Ta) ** 4
    Tb = np.float32(p.tc_emissivity / p.tc_h) * q_rad  # upper bound: f convex increasing, Newton from above
    Tb += Tg
    a4 = 4 * a
    Tb2, num, den = np.empty_like(Tb), np.empty_like(Tb), np.empty_like(Tb)
    for _ in range(5):  # Tb -= (h Tb + a Tb^4 - rhs) / (h + 4 a Tb^3)
        np.multiply(Tb, Tb, out=Tb2)
        np.multiply(a, Tb2, out=num)
        num *= Tb2
        num += np.multiply(h, Tb, out=den)
        num -= rhs
        np.multiply(a4, Tb2, out=den)
        den *= Tb
        den += h
        num /= den
        Tb -= num
    Tb -= K0
    return np.maximum(Tb, p.ambient_c)


# ---------------------------------------------------------------------------------------------
# the simulation


@dataclass
class FireRun:
    """Raw result: frame times (s), excess temperature codes (T, ny, nx) uint16 (TEMP_CODE_K K
    over ambient), per-cell ignition and burn-out times (s, inf if never), fuel load (kg/m2),
    and the fuel draw whose fire took hold (point 5; 0 when the first did)."""

    times: np.ndarray
    codes: np.ndarray
    t_ignite: np.ndarray
    t_burnout: np.ndarray
    load: np.ndarray
    draw: int = 0


def simulate(env, p: FireParams = FireParams(), seed: int | np.random.Generator = 0, progress: bool = True) -> FireRun:
    """Run the fire over [0, p.duration] on ``env``; deterministic from (env, p, seed).

    Fuel maps are drawn until one's fire takes hold (module docstring, point 5); ValueError if
    the burner has no fuel or no fire takes hold within ``p.hold_draws`` draws.
    """
    rng = fire_rng(env, seed)
    X, Y = cell_centres(env.bounds, p.cell)
    hb, hg = p.bed_flame_height, p.ground_flame_height
    spread = _Conv(X.shape, [[spread_kernel(p, hb, p.bed_contact_fraction),
                              spread_kernel(p, hg, p.ground_contact_fraction)]])
    plume = plume_kernel(p)
    sensor = _Conv(X.shape, [[plume, plume], [radiation_kernel(p, hb), radiation_kernel(p, hg)]])
    hold = min(p.hold_time, p.duration)
    for draw in range(p.hold_draws):
        fuel = fuel_map(env, p, rng)
        burner = burner_mask(env, p, X, Y) & (fuel.load > 0)
        if not burner.any():
            raise ValueError(f"fire of {env.name}: no fuel under the burner at {tuple(env.ignition)} m")
        run = _burn(env, p, fuel, burner, spread, sensor, hold, draw, progress)
        if run is not None:
            return run
    raise ValueError(f"fire of {env.name}: out before {hold:g} s in all {p.hold_draws} fuel draws (fire.hold_draws)")


def _burn(env, p: FireParams, fuel: FuelMap, burner, spread, sensor, hold: float, draw: int, progress: bool):
    """One fire on one fuel map (points 2-4), lit at ``burner``; None as soon as it is out at
    a time <= ``hold`` s (it cannot relight), else the FireRun."""
    from tqdm import tqdm

    shape = fuel.load.shape
    combustible = fuel.load > 0
    q_burn = (p.heat_of_combustion * fuel.load / fuel.residence).astype(np.float32)  # kW/m2
    q_ig = 250.0 + 1116.0 * p.moisture  # kJ/kg
    e_ig = np.where(combustible, fuel.heating * fuel.load * q_ig, np.inf).astype(np.float32)  # kJ/m2
    loss = (p.critical_flux / e_ig).astype(np.float32)  # 1/s: de/dt loss = h (T_ig - Ta) e / E_ig
    bed = fuel.bed
    residence = fuel.residence.reshape(-1)
    q_bed = np.where(bed, q_burn, 0.0)  # heat release of the burning cells: beds and ground apart
    q_ground = np.where(bed, 0.0, q_burn)

    def hrr(burning):  # q * True = q, q * False = +0 (q >= 0): np.where's numbers, 4x faster
        return q_bed * burning, q_ground * burning

    t_ig = np.full(shape, np.inf)
    t_out = np.full(shape, np.inf)
    t_ig[burner] = 0.0
    t_out[burner] = fuel.residence[burner]
    energy = np.zeros(shape, np.float32)
    unburnt = combustible & ~burner

    n_frames = int(round(p.duration / p.frame_interval)) + 1
    times = np.linspace(0.0, p.duration, n_frames)
    codes = np.zeros((n_frames,) + shape, np.uint16)
    reading = np.full(shape, p.ambient_c)
    eq = None
    decay = math.exp(-p.frame_interval / p.tc_tau)
    n_steps = int(round(p.duration / p.dt))
    steps_per_frame = p.frame_interval / p.dt
    next_frame = 1
    t = 0.0
    burning = (t_ig <= t) & (t < t_out)
    fields = None  # hrr(burning), made once per time
    desc = f"fire {env.name}" + (f" (fuel draw {draw})" if draw else "")
    bar = tqdm(total=n_steps, desc=desc, unit="s", disable=not progress, leave=False)
    for step in range(1, n_steps + 1):
        if burning.any():
            (flux,) = spread(hrr(burning) if fields is None else fields, (0,))
            gain = np.maximum(flux, 0.0)
            gain -= loss * energy
            gain *= p.dt
            energy += gain
            np.maximum(energy, 0.0, out=energy)
            new = np.flatnonzero(unburnt & (energy >= e_ig))  # cells ignited in this step
            if len(new):
                t_ig.reshape(-1)[new] = t + p.dt
                t_out.reshape(-1)[new] = t + p.dt + residence.take(new)
                unburnt.reshape(-1)[new] = False
        elif t <= hold:
            bar.close()
            return None
        t = step * p.dt
        burning = (t_ig <= t) & (t < t_out)
        fields = None
        while next_frame < n_frames and step >= next_frame * steps_per_frame - 1e-9:
            tf = times[next_frame]
            burning_f = burning if tf == t else (t_ig <= tf) & (tf < t_out)
            if burning_f.any() or reading.max() > p.ambient_c + p.store_floor_k:
                fields_f = hrr(burning_f)
                if tf == t:
                    fields = fields_f
                q_loc, q_rad = sensor(fields_f, (0, 1))
                if eq is None or not sensor.unchanged:
                    gas = p.ambient_c + mccaffrey_excess(np.maximum(q_loc, 0.0), p.sensor_height, p.ambient_c)
                    eq = bead_temperature(gas, np.maximum(q_rad, 0.0), p)
                reading -= eq
                reading *= decay
                reading += eq
                np.minimum(reading, p.ceiling_c, out=reading)
                codes[next_frame] = encode_excess(reading - p.ambient_c, inplace=True)
            next_frame += 1
        bar.update(1)
    bar.close()
    if t <= hold and not burning.any():
        return None
    return FireRun(times, codes, t_ig.astype(np.float32), t_out.astype(np.float32), fuel.load.astype(np.float32), draw)
