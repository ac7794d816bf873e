"""The benchmarks' side-by-side timing: interleaved rounds, best times, ratios in the table."""

from __future__ import annotations

from testbed.bench.side_by_side import Table, interleaved_best


def test_interleaved_best_alternates_the_functions_after_one_warm_up_each():
    calls = []
    times = interleaved_best([lambda: calls.append("a"), lambda: calls.append("b")], repeats=3)
    assert calls == ["a", "b"] * 4
    assert len(times) == 2 and all(t >= 0 for t in times)


def test_interleaved_best_keeps_the_fastest_round():
    work = iter([0, 5_000_000, 10])  # warm-up, then a slow round (tens of ms) and a fast one

    def busy():
        sum(range(next(work)))

    assert interleaved_best([busy], repeats=2)[0] < 0.005


def test_table_ratio_says_how_many_times_better_either_way(capsys):
    table = Table("baseline")
    table.row("a rate", "plans/s", 150_000.0, 50_000.0)
    table.row("a time", "s", 1.0, 4.0, higher_is_better=False)
    table.row("no baseline", "s", 2.0)
    lines = capsys.readouterr().out.splitlines()
    assert "150,000" in lines[2] and "50,000" in lines[2] and "3.00x" in lines[2]
    assert "4.00x" in lines[3] and lines[4].split()[-1] == "-"
