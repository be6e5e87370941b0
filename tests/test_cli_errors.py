"""The CLI's exit-code contract (0 ok, 1 check failed, 2 bad input, 130 interrupted,
3 internal error) and the output-path checks made before any work, as a user calls it."""

import numpy as np
import pytest

from tanspace import cli
from tanspace.cli import main


@pytest.fixture
def vec_in(tmp_path):
    rng = np.random.default_rng(3)
    v = rng.normal(size=(20, 6))
    v[:, :3] /= np.linalg.norm(v[:, :3], axis=1, keepdims=True)
    v[:, 3:] /= np.linalg.norm(v[:, 3:], axis=1, keepdims=True)
    path = tmp_path / "in.npy"
    np.save(path, v)
    return path


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    return code, capsys.readouterr().err


def test_vectors_output_must_be_npy_and_not_the_input(vec_in, capsys):
    code, err = run(capsys, "vectors", vec_in, vec_in.with_name("out"))
    assert code == 2 and "expected a file name ending in .npy" in err
    assert not vec_in.with_name("out").exists() and not vec_in.with_name("out.npy").exists()
    code, err = run(capsys, "vectors", vec_in, vec_in)
    assert code == 2 and "is the input file" in err
    assert np.load(vec_in).shape == (20, 6)  # untouched


def test_vectors_output_under_a_file_is_refused(vec_in, tmp_path, capsys):
    (tmp_path / "afile").write_text("x")
    code, err = run(capsys, "vectors", vec_in, tmp_path / "afile" / "o.npy")
    assert code == 2 and "cannot write under" in err


def test_a_header_claiming_more_rows_than_the_file_holds(tmp_path, capsys):
    path = tmp_path / "huge.npy"
    header = np.lib.format.header_data_from_array_1_0(np.zeros((1, 6)))
    header["shape"] = (10**11, 6)
    with open(path, "wb") as fh:
        np.lib.format.write_array_header_1_0(fh, header)
        fh.write(b"\0" * 48)
    code, err = run(capsys, "vectors", path, tmp_path / "o.npy")
    assert code == 2 and "header says shape (100000000000, 6)" in err


def test_render_paths_are_checked_before_any_work(tmp_path, capsys):
    (tmp_path / "afile").write_text("x")
    code, err = run(capsys, "render", "--out", tmp_path / "afile", "--scene", "wall")
    assert code == 2 and "exists and is not a folder" in err
    code, err = run(capsys, "render", "--out", tmp_path, "--name", "../../x", "--scene", "wall")
    assert code == 2 and "expected a folder name inside --out" in err
    assert not (tmp_path.parent.parent / "x").exists()


def test_too_small_a_render_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["render", "--size", "2x1"])
    assert exc.value.code == 2 and "expected WxH with 8..8192" in capsys.readouterr().err


@pytest.mark.parametrize(
    "raised, code, line",
    [(KeyboardInterrupt(), 130, "tanspace: interrupted"), (RuntimeError("boom"), 3, "a bug in tanspace")],
)
def test_interrupt_and_internal_error_codes(monkeypatch, capsys, raised, code, line):
    def fail(args):
        raise raised

    monkeypatch.setattr(cli, "cmd_bounds", fail)
    got, err = run(capsys, "bounds")
    assert got == code and line in err


def test_progress_is_plain_lines_when_stderr_is_not_a_terminal(monkeypatch):
    import io

    from tanspace.cli import progress

    clock = iter(range(0, 100, 3))
    monkeypatch.setattr(progress.time, "perf_counter", lambda: float(next(clock)))
    out = io.StringIO()  # not a terminal
    bar = progress.Progress("run", 10, stream=out)
    for _ in range(10):
        bar.advance(1)
    bar.close()
    text = out.getvalue()
    assert "\r" not in text and text.endswith("run: 100%, 30 s (eta 0 s)\n")
    assert 2 <= text.count("\n") <= 5  # a line every 10 s and the last, not one per step
