"""§5.3.1.1 read as the thesis draws it (issue 17): rooms dealt round robin along the
corridor give Figs. 5.17-5.20's intermediate states - the slow agent has 2 rooms done
when the others have 5, 5 left when they go idle, keeps 1 after the reassignment, and
the split ends 12 / 12 / 6 - for any costs; 21 turns a step and 100 a room give the
thesis's 2590 and 1681 turns within 2."""

from __future__ import annotations

from gmodsctl.experiments.search import Params, milestones, simulate


def _ms(p: Params) -> tuple[int, int, int, tuple[int, ...]]:
    w, o = simulate(p, False), simulate(p, True)
    m = milestones(w, o, p)
    return m.slow_done_at_half, m.slow_left_when_idle, m.slow_kept, m.final


def test_interleaved_deal_gives_every_figure() -> None:
    for move, search in ((1, 5), (10, 60), (21, 100), (40, 200), (5, 150)):
        assert _ms(Params(move, search, deal="interleaved")) == (2, 5, 1, (12, 12, 6))
    p = Params(21, 100, deal="interleaved")
    w, o = simulate(p, False), simulate(p, True)
    assert abs(w.turns - 2590) <= 2 and abs(o.turns - 1681) <= 2


def test_blocks_deal_is_our_first_reading() -> None:
    assert _ms(Params(10, 60)) == (1, 7, 3, (12, 12, 6))
