"""The unit-disc radio channel: symmetric links, the range edge, the loss rate, determinism."""
import numpy as np
import pytest

from network.channel import DiskChannel


def test_links_are_symmetric_discs_without_self_links():
    p = np.random.default_rng(3).uniform(0.0, 60.0, (80, 2))
    ch = DiskChannel(radio_range=15.0, loss=0.2, radio_delay=0.2)
    links = ch.links(p)
    d = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=2)
    assert (links == links.T).all() and not links.diagonal().any()
    np.testing.assert_array_equal(links, (d <= 15.0) & ~np.eye(len(p), dtype=bool))
    assert 0 < links.sum() < len(p) * (len(p) - 1)  # some pairs in range, some not
    for i in (0, 17, 79):  # the robot's mote at a mote's place hears what that mote hears (and it)
        expect = links[i].copy()
        expect[i] = True
        np.testing.assert_array_equal(ch.links_from(p[i], p), expect)


def test_range_edge_is_inclusive():
    ch = DiskChannel(radio_range=15.0, loss=0.0, radio_delay=0.2)
    p = np.array([[0.0, 0.0], [15.0, 0.0], [0.0, 15.000001], [9.0, 12.0]])  # 15 m, just over, 15 m (3-4-5)
    links = ch.links(p)
    assert links[0, 1] and links[0, 3] and not links[0, 2]
    np.testing.assert_array_equal(ch.links_from(np.array([0.0, 0.0]), p), [True, True, False, True])


def _star(n: int):
    """Node 0 at the centre, n receivers on a 10 m circle: every link is in range."""
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.vstack([[0.0, 0.0], 10.0 * np.column_stack([np.cos(a), np.sin(a)])])


@pytest.mark.parametrize("loss", [0.05, 0.2, 0.5])
def test_loss_rate_matches_the_setting(loss):
    n = 20_000
    ch = DiskChannel(radio_range=15.0, loss=loss, radio_delay=0.2)
    links = np.zeros((n + 1, n + 1), bool)
    links[0, 1:] = True  # the star's spokes only: receivers are out of each other's range
    tx, rx, tried = ch.receive(links, np.array([0]), np.ones(n + 1, bool), np.random.default_rng(11))
    assert tried.tolist() == [n] and (tx == 0).all() and len(np.unique(rx)) == len(rx)
    lost = 1.0 - len(rx) / n
    assert abs(lost - loss) < 4.0 * np.sqrt(loss * (1 - loss) / n)  # 4 binomial standard errors


def test_dead_radios_hear_nothing_and_loss_zero_draws_nothing():
    p = _star(6)
    ch = DiskChannel(radio_range=15.0, loss=0.0, radio_delay=0.2)
    links = ch.links(p)
    can_hear = np.ones(len(p), bool)
    can_hear[[2, 5]] = False
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    tx, rx, tried = ch.receive(links, np.array([0]), can_hear, rng)
    assert sorted(rx.tolist()) == [1, 3, 4, 6] and tried.tolist() == [4]
    assert rng.bit_generator.state == state  # no loss: the stream is untouched


def test_receptions_depend_only_on_the_generator_state():
    p = np.random.default_rng(5).uniform(0.0, 40.0, (60, 2))
    ch = DiskChannel(radio_range=15.0, loss=0.3, radio_delay=0.2)
    links, senders, alive = ch.links(p), np.array([3, 7, 7, 20]), np.ones(len(p), bool)

    def draw(seed):
        return ch.receive(links, senders, alive, np.random.default_rng(seed))

    for a, b in zip(draw(42), draw(42)):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(draw(42)[1], draw(43)[1])
    tx, rx, tried = draw(42)
    assert (links[senders[tx], rx]).all()  # every reception is over a link
    assert tried.tolist() == links[senders].sum(axis=1).tolist()
