"""Parameters of the simulated sensor network (SPEC sections 2 to 4). Units: m, s, degC, mJ."""
from __future__ import annotations

import math
from dataclasses import dataclass

STRATEGIES = ("spatiotemporal", "border")
LIE_MODES = ("stuck", "offset")


@dataclass(frozen=True)
class NetworkConfig:
    """Radio, query, border-response, failure and robot-side bookkeeping settings.

    Radio: unit-disc links of ``radio_range`` m; each hop costs ``radio_delay`` + ``processing_delay``
    s; every receiver loses a packet independently with probability ``loss`` (no ARQ).
    Queries: one every ``query_period`` s centred at the robot, radius ``query_range`` m (inf =
    global), motes answer every ``t_p`` s until ``t_r + dt``.
    Border-response (rules in ``network.mote``): ``border_threshold`` degC; a parent declares a
    child missing after ``silence_ticks`` of its own data periods without hearing it, more on a
    lossy channel (``network.mote.report_periods``: 9 periods at loss 0.2), and lists it in
    ``network.mote.report_tries`` messages, enough that one gets through with chance at least
    ``1 - report_miss``. Liveness is aggregated: every data message carries the ids of the
    quiet-low motes its sender knows alive in the current ``liveness_epoch`` s, in a
    ``payload_bytes`` packet (``network.messages.data_layout``); depth-1 quiet-low motes relay it
    to the robot every ``network.mote.relay_period`` s; quiet-high motes (never listed) forward
    heartbeats so that all tries in one robot timeout window are lost with chance at most
    ``heartbeat_miss`` given the loss and their depth, at least ``heartbeat_min_tries`` a window.
    Failures: a mote dies above ``destroy_temperature`` degC; a ``failure_rate`` fraction breaks at
    ``failure_time`` s; a ``lying_fraction`` of motes report ``lie_value`` (stuck, degC) or their
    reading plus ``lie_value`` (offset, degC).
    Robot view (``network.robot_view``): a mote whose last delivered message was meant to be
    followed by more (border flag on, or any spatiotemporal message) is declared missing after
    ``network.robot_view.flagged_window`` s of silence (``missing_after`` query periods; with
    ``flagged_miss`` > 0, longer where loss and hop count make that much silence of a live mote
    likelier than ``flagged_miss``); a quiet one after ``quiet_missing_after`` query periods; a
    parent's report keeps a mote missing until the robot hears of it again.
    Energy per packet, MICA2-like: Crossbow's MPR/MIB manual gives 12 mA transmitting and 8 mA
    receiving at 3 V; a 36-byte TinyOS packet at 38.4 kbaud Manchester-coded (19.2 kbit/s) is
    15 ms on air, so 3 V * 12 mA * 15 ms = 0.54 mJ to send, 3 V * 8 mA * 15 ms = 0.36 mJ to
    receive (radio only: no preamble, idle listening, MAC back-off or CPU).
    Pick-up points (``network.pickup``): with ``pickup`` on, each query names the mote nearest
    the point of the robot's route it expects to reach ``pickup_lead`` s after the query's issue;
    answers are routed to that mote, which holds them and hands them on when it hears the robot's
    mote (which beacons every ``beacon_period`` s); held answers expire ``pickup_hold`` s after
    the query's pick-up time.
    Motes that sleep and make noise (``network.duty``, ``network.energy``): each reading gets
    Gaussian noise of std ``noise_c`` degC; each mote's radio is awake ``awake_fraction`` of every
    ``duty_period`` s (staggered per mote), and a packet for a sleeping mote waits for its next
    wake-up. Energy per mote: the per-packet figures above, ``listen_mw`` mW while awake and idle
    (3 V * 8 mA, the CC1000 receiving), ``sleep_mw`` mW asleep (3 V * 15 uA, the MICA2's sleep
    current), each packet ``packet_airtime`` s on air; a mote's battery holds ``battery_j`` J
    (2 AA alkaline cells in series: 2.5 Ah * 3 V = 27 kJ).
    """

    radio_range: float = 15.0
    radio_delay: float = 0.2
    processing_delay: float = 0.2
    loss: float = 0.2
    strategy: str = "spatiotemporal"
    query_range: float = math.inf
    t_p: float = 2.0
    dt: float = 10.0
    query_period: float = 10.0
    border_threshold: float = 70.0
    destroy_temperature: float = 150.0
    failure_rate: float = 0.0
    failure_time: float = math.inf
    lying_fraction: float = 0.0
    lie_mode: str = "stuck"
    lie_value: float = 20.0
    silence_ticks: int = 3
    missing_after: float = 8.0
    quiet_missing_after: float = 30.0
    heartbeat_miss: float = 1e-6
    heartbeat_min_tries: int = 3
    report_miss: float = 0.01
    flagged_miss: float = 0.0
    liveness_epoch: float = 40.0
    payload_bytes: int = 29
    tx_energy_mj: float = 0.54
    rx_energy_mj: float = 0.36
    pickup: bool = False
    pickup_lead: float = 10.0  # s after a query's issue at which the robot expects to pass its pick-up point
    pickup_hold: float = 60.0  # s after the pick-up time at which a held answer is dropped
    beacon_period: float = 2.0  # s between the robot's mote's beacons (pick-up only)
    noise_c: float = 0.0  # degC: std of the Gaussian noise on each reading
    awake_fraction: float = 1.0  # fraction of each duty period a mote's radio is on
    duty_period: float = 1.0  # s: one sleep/wake cycle
    listen_mw: float = 24.0  # mW with the radio on and idle
    sleep_mw: float = 0.045  # mW asleep
    packet_airtime: float = 0.015  # s on air per packet
    battery_j: float = 27000.0  # J per mote

    @property
    def hop_delay(self) -> float:
        """Seconds per hop: radio plus processing delay."""
        return self.radio_delay + self.processing_delay

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        def bad(name, why):
            raise ValueError(f"{name}: {why}, got {getattr(self, name)!r}")

        for name in ("radio_range", "t_p", "dt", "query_period", "query_range"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or math.isnan(v) or v <= 0:
                bad(name, "must be > 0")
        for name in ("radio_range", "t_p", "dt", "query_period"):
            if math.isinf(getattr(self, name)):
                bad(name, "must be finite")
        for name in ("radio_delay", "processing_delay", "tx_energy_mj", "rx_energy_mj", "failure_time"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or math.isnan(v) or v < 0:
                bad(name, "must be >= 0")
        if self.hop_delay <= 0:
            bad("processing_delay", "radio_delay + processing_delay must be > 0")
        for name in ("loss", "failure_rate", "lying_fraction"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not 0.0 <= v <= 1.0:
                bad(name, "must be in [0, 1]")
        if self.strategy not in STRATEGIES:
            bad("strategy", f"must be one of {', '.join(STRATEGIES)}")
        if self.lie_mode not in LIE_MODES:
            bad("lie_mode", f"must be one of {', '.join(LIE_MODES)}")
        for name in ("border_threshold", "destroy_temperature", "lie_value"):
            if not math.isfinite(getattr(self, name)):
                bad(name, "must be finite")
        for name in ("silence_ticks", "heartbeat_min_tries"):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                bad(name, "must be an integer >= 1")
        for name in ("heartbeat_miss", "report_miss"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not 0.0 < v < 1.0:
                bad(name, "must be a probability in (0, 1)")
        v = self.flagged_miss
        if not isinstance(v, (int, float)) or not 0.0 <= v < 1.0:
            bad("flagged_miss", "must be 0 (a fixed flagged timeout) or a probability in (0, 1)")
        for name in ("missing_after", "quiet_missing_after"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                bad(name, "must be a finite number of query periods > 0")
        v = self.liveness_epoch
        if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            bad("liveness_epoch", "must be a finite number of s > 0")
        if v >= (self.quiet_missing_after - 1) * self.query_period:
            bad("liveness_epoch", "must be shorter than (quiet_missing_after - 1) query periods, or listed motes go missing")
        if not isinstance(self.pickup, bool):
            bad("pickup", "must be true or false")
        for name in ("pickup_lead", "listen_mw", "sleep_mw", "packet_airtime", "noise_c"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                bad(name, "must be a finite number >= 0")
        for name in ("pickup_hold", "beacon_period", "duty_period", "battery_j"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                bad(name, "must be a finite number > 0")
        v = self.awake_fraction
        if not isinstance(v, (int, float)) or not 0.0 < v <= 1.0:
            bad("awake_fraction", "must be in (0, 1]")
        v = self.payload_bytes
        if not isinstance(v, int) or isinstance(v, bool) or v < 16:
            bad("payload_bytes", "must be an integer >= 16 (a 10-byte header, missing ids and a bitmap)")
