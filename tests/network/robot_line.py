"""Two robots' motes at the ends of a line of motes: the set-up of the several-robots network tests."""
import numpy as np

LINE = np.array([[x, 0.0] for x in range(0, 101, 10)], dtype=float)  # 11 motes 10 m apart
A, B = np.array([0.0, 2.0]), np.array([100.0, 2.0])  # two robots at the ends: 10 hops apart


def cold(t):
    """Every mote reads 20 degC at any time t (s)."""
    return np.full(len(LINE), 20.0)


def advance(net, t_end, t0=0.0, step=0.1):
    """Advance ``net`` to ``t_end`` s in ``step`` s steps, robot 0 at A and robot 1 at B; returns
    each robot's deliveries."""
    got = [[], []]
    t = t0
    while t < t_end - 1e-9:
        t = round(t + step, 6)
        net.place(1, B)
        got[0] += net.advance(t, A, robot=0)
        got[1] += net.advance(t, B, robot=1)
    return got
