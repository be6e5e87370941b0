"""`tanspace vectors --engine model`: outputs, and a clear one-line error for
every kind of bad input."""

import subprocess
import sys

import numpy as np
import pytest

from tanspace.cli import main
from tanspace.model.f9_fixed import f9_fixed
from tanspace.model.fixed import dequantize, quantize
from tanspace.model.spec import DEFAULT
from tanspace.model.vectorsets import pairs


@pytest.fixture
def rows():
    a, n = pairs("sphere", 500, seed=3)
    return np.concatenate([a, n], axis=1)


def test_model_outputs_and_raw(tmp_path, rows):
    np.save(tmp_path / "in.npy", rows)
    assert main(["vectors", str(tmp_path / "in.npy"), str(tmp_path / "out.npy"), "--raw"]) == 0
    out = np.load(tmp_path / "out.npy")
    raw = np.load(tmp_path / "out.raw.npy")
    q = quantize(rows, DEFAULT)
    np.testing.assert_equal(raw, f9_fixed(q[:, :3], q[:, 3:], DEFAULT))
    np.testing.assert_equal(out, dequantize(raw, DEFAULT.frac_bits))
    assert out.dtype == np.float64 and out.shape == (500, 3)


def test_console_script(tmp_path, rows):
    np.save(tmp_path / "in.npy", rows)
    exe = [sys.executable, "-m", "tanspace.cli"]
    res = subprocess.run(
        [*exe, "vectors", str(tmp_path / "in.npy"), str(tmp_path / "o.npy"), "--variant", "tbn"],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    assert np.load(tmp_path / "o.npy").shape == (500, 3)


def _bad(tmp_path, capsys, arr=None, raw_bytes=None, variant="fig2"):
    path = tmp_path / "bad.npy"
    if raw_bytes is not None:
        path.write_bytes(raw_bytes)
    elif arr is not None:
        np.save(path, arr)
    code = main(["vectors", str(path), str(tmp_path / "o.npy"), "--variant", variant])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and str(path) in err[0]
    assert not (tmp_path / "o.npy").exists()
    return err[0]


def test_nan_names_row_and_column(tmp_path, capsys, rows):
    rows[17, 4] = np.nan
    assert "row 17, column 4: nan" in _bad(tmp_path, capsys, rows)


def test_out_of_range_names_the_value(tmp_path, capsys, rows):
    rows[3, 1] = 2.5
    msg = _bad(tmp_path, capsys, rows)
    assert "row 3, column 1: 2.5" in msg and "expected a finite value in [-2.0," in msg


def test_wrong_shape(tmp_path, capsys, rows):
    assert "expected (M, 6)" in _bad(tmp_path, capsys, rows[:, :5])
    assert "expected (M, 6)" in _bad(tmp_path, capsys, rows[:, 0])
    assert "expected (M, 6) or (M, 12)" in _bad(tmp_path, capsys, rows[:, :5], variant="tbn")


def test_wrong_dtype(tmp_path, capsys, rows):
    assert "expected float64" in _bad(tmp_path, capsys, rows.astype(np.int32))


def test_not_npy_and_missing(tmp_path, capsys):
    assert "not a NumPy .npy file" in _bad(tmp_path, capsys, raw_bytes=b"Ax,Ay\n1,2\n")
    code = main(["vectors", str(tmp_path / "none.npy"), str(tmp_path / "o.npy")])
    assert code == 2 and "no such file" in capsys.readouterr().err


def test_tbn_needs_a_frame_at_the_pole(tmp_path, capsys, rows):
    rows[5, 3:] = [0.0, 1.0, 0.0]
    assert "row 5" in _bad(tmp_path, capsys, rows, variant="tbn")


@pytest.mark.sim
@pytest.mark.parametrize("sim", ["icarus", "verilator"])
@pytest.mark.parametrize("variant", ["fig2", "fig2_ii2", "pipe"])
def test_rtl_engine_matches_the_model(tmp_path, rows, sim, variant):
    a, n = pairs("pole", 3000, seed=9)
    many = np.concatenate([rows, np.concatenate([a, n], axis=1)])
    np.save(tmp_path / "in.npy", many)
    assert (
        main(
            [
                "vectors",
                str(tmp_path / "in.npy"),
                str(tmp_path / "rtl.npy"),
                "--engine",
                "rtl",
                "--sim",
                sim,
                "--variant",
                variant,
                "--raw",
            ]
        )
        == 0
    )
    assert main(["vectors", str(tmp_path / "in.npy"), str(tmp_path / "model.npy"), "--raw"]) == 0
    np.testing.assert_equal(np.load(tmp_path / "rtl.raw.npy"), np.load(tmp_path / "model.raw.npy"))


@pytest.mark.sim
def test_rtl_engine_reports_a_mismatch(tmp_path, rows, capsys, monkeypatch):
    """The batch check is real: a model that disagrees in one row fails the run."""
    from tanspace.registry import Design

    real = Design.outputs

    def off_by_one(self, vectors, spec):
        out = real(self, vectors, spec).copy()
        if len(out) > 123:
            out[123, 1] += 1
        return out

    monkeypatch.setattr(Design, "outputs", off_by_one)
    np.save(tmp_path / "in.npy", rows)
    code = main(["vectors", str(tmp_path / "in.npy"), str(tmp_path / "o.npy"), "--engine", "rtl", "--sim", "verilator"])
    err = capsys.readouterr().err
    assert code == 1 and "1 of 500 outputs differ" in err and "row 123" in err


def test_robust_axis_column(tmp_path, rows, capsys):
    axis = (np.arange(len(rows)) % 2).astype(float)[:, None]
    np.save(tmp_path / "in.npy", np.concatenate([rows, axis], axis=1))
    assert main(["vectors", str(tmp_path / "in.npy"), str(tmp_path / "o.npy"), "--variant", "robust"]) == 0
    capsys.readouterr()
    (tmp_path / "o.npy").unlink()
    bad = np.concatenate([rows, axis + 0.5], axis=1)
    assert "row 0, column 6: 0.5 is not an axis bit" in _bad(tmp_path, capsys, bad, variant="robust")


@pytest.mark.sim
def test_robust_rtl_engine(tmp_path, rows):
    axis = (np.arange(len(rows)) % 2).astype(float)[:, None]
    np.save(tmp_path / "in.npy", np.concatenate([rows, axis], axis=1))
    for engine, sim in (("rtl", ["--sim", "verilator"]), ("model", [])):
        args = ["vectors", str(tmp_path / "in.npy"), str(tmp_path / f"{engine}.npy"), "--variant", "robust", "--raw"]
        assert main([*args, "--engine", engine, *sim]) == 0
    np.testing.assert_equal(np.load(tmp_path / "rtl.raw.npy"), np.load(tmp_path / "model.raw.npy"))
