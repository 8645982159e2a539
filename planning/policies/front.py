"""The fire's advance, estimated from the readings the robot holds: a front-arrival model.

Model. Each mote site is cool until the fire front reaches it, hot (at or above the safety
threshold) while its fuel burns, then cool again. From each mote's reading history (the readings
and their times, as the robot received them) the model keeps:

- its crossing time ``t_hot``: when it first read at or above the threshold, interpolated
  linearly between the reading before and the first hot one ("bracketed"), or the time of its
  first reading if that was already hot. A mote may also be known cool later than its last
  reading (``heard``: a border-response network lists quiet motes alive below the threshold
  without their readings); the bracket then starts at that time, with the last reading's value.
  A mote that went MISSING (how a mote the fire destroyed looks) crossed when it was last heard
  (read or listed); one never heard, no later than it was first seen missing
  or, when the ignition is known, than a front from the ignition at the prior speed would have
  reached it. A missing mote heard again cool was not burning;
- its cooling time, once a crossed mote reads below the threshold again.

From these, per mote:

- front speed: Huygens' principle says a site is reached from whichever burning site reaches it
  first, t_j = min_i (t_i + d_ij / v), so each bracketed crossing j bounds v <= d_ij / (t_j - t_i)
  over its bracketed neighbours i (within ``neighbour_m``) that crossed before; the tightest bound
  is that crossing's speed (``local_speeds``: a crossed mote without one takes its neighbours'
  median, else the overall median ``speed()``, else the prior ``front_speed``; clipped to
  [``MIN_SPEED``, ``MAX_SPEED``]);
- arrival (``arrival``): a crossed mote's crossing time; for a cool one the earliest
  t_i + d / v_i over the crossed motes i (inf when none has crossed), but no sooner than its
  last reading plus the lead its temperature then implies (``LEAD_TABLE``: a site at 22 degC is
  rarely reached within 4 minutes, one at 55 degC often within half a minute);
- burn-out (``burnout``): a cooling already read, else crossing (or predicted arrival) plus the
  burn duration: the ``BURN_PERCENTILE`` of the observed hot spells once ``MIN_SAMPLES`` are
  known, else the prior ``burn_s``. A destroyed mote is assumed to burn out like any other,
  though it is never heard again.

Why arrival times (and the temperature only as a bound): a site's temperature stays within a few
tens of degrees of ambient until the front is a few metres away, then jumps by hundreds of degrees
within a reading or two, so extrapolating a site's own readings predicts the jump late or never;
the front's position moves more smoothly, at a speed the crossing times of neighbouring motes
measure. The fire does not spread at one speed (fuel beds burn fast, the ground fuel between
them slowly), which is why the speeds are local and the temperature bound is needed. On a front
of constant speed crossing the mote grid the arrival error is the crossing-time error (a reading
period) plus the speed error times the distance (see the policy tests); on the paper's fires it
is measured by ``experiments.study.front_error``.

Units: m, s, degC. Knows only positions and readings: no fire field.
"""
from __future__ import annotations

import math

import numpy as np


#: Crossings needed before the median of the observed front speeds (or hot spells) replaces the prior.
MIN_SAMPLES = 3
#: Limits (m/s) of the front-speed estimate.
MIN_SPEED, MAX_SPEED = 0.005, 2.0
#: A site reading T degC (first row) is not reached by the front sooner than this (s, second
#: row, linear between): the 10th percentile of the time to arrival of mote sites at that
#: temperature, over the fires of environments 10..14 (pre-heating rises as the front nears; a
#: front much faster than those fires' would be predicted late).
LEAD_TABLE = (np.array([21.0, 23.5, 27.5, 32.5, 37.5, 45.0, 55.0, 65.0, 70.0]),
              np.array([422.0, 250.0, 164.0, 114.0, 88.0, 54.0, 26.0, 4.0, 0.0]))
#: Percentile of the observed hot spells taken as the burn duration (above the median: a site
#: believed cool too early is the dangerous error).
BURN_PERCENTILE = 75.0


class FrontModel:
    """Reading history per mote -> crossing times, front speed, predicted arrival and burn-out.

    positions (M, 2) m; threshold degC; front_speed (m/s) and burn_s (s): the priors;
    neighbour_m: distance (m) within which two motes count as neighbours for the speed estimate;
    ignition: (x m, y m, t s) where and when the fire started, if known (it dates the
    destruction of motes never heard).
    """

    def __init__(self, positions, threshold: float, front_speed: float, burn_s: float, neighbour_m: float = 15.0,
                 ignition=None):
        self.positions = np.asarray(positions, float).reshape(-1, 2)
        # a mote never heard that is missing was reached no later than the prior front from the
        # ignition (x, y m, t s), if it is known, would have reached it
        self._prior_hot = np.full(len(self.positions), math.inf)
        if ignition is not None:
            x, y, t0 = (float(v) for v in ignition)
            self._prior_hot = t0 + np.hypot(self.positions[:, 0] - x, self.positions[:, 1] - y) / float(front_speed)
        self.threshold = float(threshold)
        self.front_speed = float(front_speed)
        self.burn_s = float(burn_s)
        m = len(self.positions)
        self.last_time = np.full(m, -math.inf)  # reading time (s) of the latest reading
        self.last_temp = np.full(m, math.nan)
        self.cool_time = np.full(m, -math.inf)  # latest time (s) it was known below the threshold
        self.t_hot = np.full(m, math.nan)  # crossing time (s); nan while cool
        self.read_hot = np.zeros(m, bool)  # the crossing was read (not inferred from a missing mote)
        self.bracketed = np.zeros(m, bool)  # ... between a cool reading and a hot one (its time is known)
        self.t_cool = np.full(m, math.nan)  # time (s) it read below the threshold again after a crossing
        d = np.hypot(*(self.positions[:, None, :] - self.positions[None, :, :]).transpose(2, 0, 1))
        self._dist = d
        self._near = (d <= neighbour_m) & (d > 0)

    def observe(self, temps, missing, times, t: float, heard=None) -> None:
        """Take in the latest reading (degC, NaN = never heard), whether it is missing (bool) and the
        reading time (s) of every mote at time t (s); ``heard`` (optional, (M,) s): the latest
        time each mote was known alive, below the threshold unless that was its reading."""
        temps = np.asarray(temps, float).reshape(-1)
        missing = np.asarray(missing, bool).reshape(-1)
        times = np.asarray(times, float).reshape(-1)
        if not len(temps) == len(missing) == len(times) == len(self.positions):
            raise ValueError(f"expected {len(self.positions)} readings, missing flags and times")
        if heard is not None:
            heard = np.asarray(heard, float).reshape(-1)
            if len(heard) != len(self.positions):
                raise ValueError(f"expected {len(self.positions)} heard times")
        new = np.isfinite(times) & (times > self.last_time) & np.isfinite(temps)
        thr = self.threshold
        if heard is not None:  # listed alive (so cool) since its last reading
            listed = ~new & np.isfinite(heard) & np.isnan(self.t_hot)
            self.cool_time[listed] = np.maximum(self.cool_time[listed], heard[listed])
        for i in np.flatnonzero(new).tolist():
            temp, tr = temps[i], times[i]
            if math.isnan(self.t_hot[i]):
                if temp >= thr:
                    t0, temp0 = self.last_time[i], self.last_temp[i]
                    ok = math.isfinite(t0) and temp0 < thr
                    if ok and self.cool_time[i] > t0:
                        t0 = self.cool_time[i]
                    self.t_hot[i] = t0 + (thr - temp0) / (temp - temp0) * (tr - t0) if ok else tr
                    self.read_hot[i], self.bracketed[i] = True, ok
            elif not self.read_hot[i] and temp < thr:  # missing, then heard again cool: not a fire
                self.t_hot[i] = math.nan
            elif math.isnan(self.t_cool[i]) and temp < thr and self.read_hot[i]:
                t0, temp0 = self.last_time[i], self.last_temp[i]
                self.t_cool[i] = t0 + (temp0 - thr) / (temp0 - temp) * (tr - t0)
            self.last_time[i], self.last_temp[i] = tr, temp
            if temp < thr and math.isnan(self.t_hot[i]):
                self.cool_time[i] = max(self.cool_time[i], tr, -math.inf if heard is None else heard[i])
        lost = missing & np.isnan(self.t_hot)
        if lost.any():
            seen = np.maximum(self.last_time, self.cool_time)
            known = np.isfinite(seen)
            self.t_hot[lost] = np.where(known[lost], seen[lost], np.minimum(float(t), self._prior_hot[lost]))

    @property
    def crossed(self) -> np.ndarray:
        """(M,) bool: the front has reached the mote (hot now, or burnt out)."""
        return np.isfinite(self.t_hot)

    def _bounds(self) -> np.ndarray:
        """(M,) each bracketed crossing's tightest Huygens bound on the front speed (m/s) from the
        bracketed crossings of its neighbours (nan where there is none)."""
        t = self.t_hot
        out = np.full(len(t), math.nan)
        for j in np.flatnonzero(self.bracketed).tolist():
            earlier = self._near[j] & self.bracketed & (t < t[j])
            if earlier.any():
                out[j] = float((self._dist[j, earlier] / (t[j] - t[earlier])).min())
        return out

    def speed(self) -> float:
        """Front speed estimate (m/s): median over read crossings of the tightest Huygens bound."""
        b = self._bounds()
        b = b[np.isfinite(b)]
        v = float(np.median(b)) if len(b) >= MIN_SAMPLES else self.front_speed
        return min(max(v, MIN_SPEED), MAX_SPEED)

    def local_speeds(self) -> np.ndarray:
        """(M,) speed (m/s) the front had at each crossed mote: its own bound, else the median of
        its crossed neighbours' bounds, else the overall estimate (nan where not crossed)."""
        b = self._bounds()
        v = self.speed()
        out = np.where(self.crossed, v, math.nan)
        has = np.isfinite(b)
        for j in np.flatnonzero(self.crossed).tolist():
            if has[j]:
                out[j] = b[j]
            else:
                nb = b[self._near[j] & has]
                if len(nb):
                    out[j] = float(np.median(nb))
        return np.clip(out, MIN_SPEED, MAX_SPEED)

    def burn_duration(self) -> float:
        """Hot-spell estimate (s): the ``BURN_PERCENTILE`` of the observed ones, else the prior."""
        spells = (self.t_cool - self.t_hot)[np.isfinite(self.t_cool)]
        return float(np.percentile(spells, BURN_PERCENTILE)) if len(spells) >= MIN_SAMPLES else self.burn_s

    def arrival(self, t: float, speeds=None) -> np.ndarray:
        """(M,) predicted fire time (s) of the front's arrival at each mote (see the module docstring)."""
        v = self.local_speeds() if speeds is None else speeds
        out = self.t_hot.copy()
        cool = ~self.crossed
        src = np.flatnonzero(self.crossed)
        if len(src) and cool.any():
            eta = (self.t_hot[src][None, :] + self._dist[np.ix_(cool, src)] / v[src][None, :]).min(axis=1)
            last = self.last_time[cool]
            lead = np.interp(np.nan_to_num(self.last_temp[cool], nan=np.inf), *LEAD_TABLE)  # its last reading's
            out[cool] = np.where(np.isfinite(last), np.maximum(eta, last + lead), eta)
        else:
            out[cool] = math.inf
        return out

    def burnout(self, duration: float | None = None) -> np.ndarray:
        """(M,) predicted fire time (s) at which each crossed mote's site is cool again (nan if not
        crossed); a cooling already read is kept."""
        d = self.burn_duration() if duration is None else duration
        return np.where(np.isfinite(self.t_cool), self.t_cool, self.t_hot + d)

    def schedule(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(arrival (M,), burn-out (M,)) fire times (s) at t (s): a cool mote burns out one burn
        duration after its predicted arrival; inf where no arrival is predicted."""
        d = self.burn_duration()
        arrive = self.arrival(t)
        out = self.burnout(d)
        cool = ~self.crossed
        out[cool] = arrive[cool] + d
        return arrive, out
