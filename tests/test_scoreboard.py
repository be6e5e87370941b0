"""The scoreboard itself: it must see drops, duplicates, reordering and wrong
values, and count what a reset flushes (tb/streams.py, pure Python)."""

from tb.streams import Item, Scoreboard


def board_with(n: int) -> Scoreboard:
    b = Scoreboard("t")
    for i in range(n):
        b.expect(Item(i, data=i, expect=100 + i))
    return b


def decode(word):
    return (word,)


def test_clean_run():
    b = board_with(3)
    for w in (100, 101, 102):
        b.observe(w)
    assert b.matched == 3 and not b.report(decode)


def test_dropped_output_is_missing():
    b = board_with(3)
    b.observe(100)
    b.observe(102)  # 101 lost: 102 arrives in its place
    problems = b.report(decode)
    assert any("reordered" in p or "wrong value" in p for p in problems)
    assert any("outputs missing" in p for p in problems)


def test_reordered_outputs_are_named():
    b = board_with(3)
    b.observe(101)
    assert "reordered: this is the output for input #1" in b.mismatches[0].diagnosis


def test_duplicate_is_named():
    b = board_with(2)
    b.observe(100)
    b.observe(100)
    assert "duplicate of the output for input #0" in b.mismatches[0].diagnosis
    b2 = board_with(1)
    b2.observe(100)
    b2.observe(100)  # nothing pending any more
    assert "duplicate of the output for input #0" in b2.unexpected[0][1]


def test_wrong_value_and_reset_flush():
    b = board_with(4)
    b.observe(999)
    assert b.mismatches[0].diagnosis == "wrong value"
    b.reset()
    assert b.flushed_by_reset == 3 and not b.expected


def test_a_mismatch_names_its_input_and_the_fields_that_differ():
    b = board_with(2)
    b.observe(100)
    b.observe(7)
    (line,) = b.report(lambda w: (w, 0, 1), rows=[[1, 2, 3], [4, 5, 6]])
    assert "input #1 [4, 5, 6]: A'x 7 (model 101)" in line and "A'y" not in line
