"""The CLI's exit-code contract (0 ok, 1 check failed, 2 bad input, 130 interrupted,
3 internal error) and the output-path checks made before any work, as a user calls it."""

import numpy as np
import pytest

from tanspace.cli import bounds as cli_bounds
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


def test_vectors_sim_without_the_rtl_engine_is_refused(vec_in, capsys):
    out = vec_in.with_name("o.npy")
    code, err = run(capsys, "vectors", vec_in, out, "--sim", "icarus")
    assert code == 2 and "--sim icarus needs --engine rtl" in err
    assert not out.exists()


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


def test_an_output_under_a_folder_no_one_can_write_is_refused_even_as_root(vec_in, capsys):
    """Permission bits do not stop root; writing does. /proc takes no new files."""
    code, err = run(capsys, "render", "--out", "/proc/tanspace-test", "--scene", "wall")
    assert code == 2 and "--out /proc/tanspace-test: cannot write under /proc" in err
    code, err = run(capsys, "vectors", vec_in, "/proc/tanspace-test/o.npy")
    assert code == 2 and "cannot write under /proc" in err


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

    monkeypatch.setattr(cli_bounds, "run", fail)
    got, err = run(capsys, "bounds")
    assert got == code and line in err


def test_progress_is_plain_lines_when_stderr_is_not_a_terminal(monkeypatch):
    import io

    from tanspace import progress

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


def _png_header_only(path, w, h, depth):
    """A PNG whose header claims w x h (8- or 16-bit RGB) over a few bytes of data."""
    import struct
    import zlib

    def chunk(kind, payload):
        return struct.pack(">I", len(payload)) + kind + payload + struct.pack(">I", zlib.crc32(kind + payload))

    ihdr = struct.pack(">IIBBBBB", w, h, depth, 2, 0, 0, 0)
    data = zlib.compress(b"\0" * 64)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", data) + chunk(b"IEND", b""))
    return path


@pytest.mark.parametrize("depth", [8, 16])
def test_maps_too_large_are_refused_from_their_header(tmp_path, capsys, depth):
    path = _png_header_only(tmp_path / f"big{depth}.png", 20000, 20000, depth)
    code, err = run(capsys, "render", "--normal-map", path, "--out", tmp_path, "--scene", "wall")
    assert code == 2 and "20000 x 20000 texels: more than the 67,108,864" in err


def test_invalid_texels_are_counted_and_strict_map_refuses_them(tmp_path, capsys):
    import json

    from PIL import Image

    rgb = np.full((16, 24, 3), (128, 128, 255), dtype=np.uint8)
    rgb[:4] = 0  # a black background band: not normals
    Image.fromarray(rgb).save(tmp_path / "m.png")
    code, err = run(capsys, "render", "--normal-map", tmp_path / "m.png", "--strict-map", "--out", tmp_path)
    assert code == 2 and "96 of 384 texels (25.00%) are not unit tangent-space normals" in err
    code, err = run(
        capsys,
        "render",
        "--normal-map",
        tmp_path / "m.png",
        "--scene",
        "wall",
        "--variant",
        "pipe",
        "--sim",
        "icarus",
        "--out",
        tmp_path,
        "--name",
        "m",
    )
    assert code == 0 and "warning: " in err and "96 of 384 texels" in err
    stats = json.loads((tmp_path / "m" / "wall" / "stats.json").read_text())
    assert stats["map_invalid_texels"] == 96


def test_a_height_strength_that_overflows_is_a_clear_error(tmp_path, capsys):
    from PIL import Image

    Image.fromarray(np.arange(64, dtype=np.uint8).reshape(8, 8) * 4).save(tmp_path / "h.png")
    code, err = run(capsys, "render", "--height", tmp_path / "h.png", "--strength", "1e300", "--out", tmp_path)
    assert code == 2 and "the slopes overflow" in err


def test_identical_images_have_a_null_psnr_and_stats_are_strict_json():
    from tanspace.render.shade import image_stats, psnr_text

    img = np.zeros((4, 4, 3), dtype=np.uint8)
    stats = image_stats(img, img, np.ones((4, 4), dtype=bool))
    assert stats["psnr_db"] is None and psnr_text(stats["psnr_db"]) == "inf"


def test_a_scene_folder_is_replaced_whole(tmp_path, capsys):
    """The scene folder is written beside its place and swapped in: nothing of an
    older run survives in it, and no partial folder is left."""
    old = tmp_path / "r" / "wall"
    old.mkdir(parents=True)
    (old / "stale.png").write_bytes(b"old")
    argv = ["render", "--scene", "wall", "--variant", "pipe", "--sim", "icarus", "--map-size", "16x8"]
    code, _ = run(capsys, *argv, "--out", tmp_path, "--name", "r")
    assert code == 0
    assert not (old / "stale.png").exists() and (old / "stats.json").exists()
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == ["wall"]


def test_an_interrupted_first_render_leaves_nothing(tmp_path, capsys, monkeypatch):
    """Ctrl-C in the middle of the bands: 130, one line, and no folder of the render
    (not even an empty one); an older scene folder beside it is untouched."""
    import tanspace.render.run as render_run

    (tmp_path / "out" / "older").mkdir(parents=True)
    calls = []

    def interrupted(*args, **kwargs):
        calls.append(args[0])
        raise KeyboardInterrupt

    monkeypatch.setattr(render_run, "_render_band", interrupted)
    argv = ["render", "--scene", "wall", "--variant", "pipe", "--sim", "icarus", "--map-size", "16x8"]
    code, err = run(capsys, *argv, "--out", tmp_path / "out" / "new", "--name", "r")
    assert calls and code == 130 and err.strip().splitlines()[-1] == "tanspace: interrupted"
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["older"]


def test_sigterm_in_mid_render_cleans_up_like_ctrl_c(tmp_path, capsys, monkeypatch):
    import os
    import signal
    import time

    import tanspace.render.run as render_run

    def terminated(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(1)  # still at work when the main thread stops waiting
        raise AssertionError("not reached: the render stops first")

    monkeypatch.setattr(render_run, "_render_band", terminated)
    before = signal.getsignal(signal.SIGTERM)
    argv = ["render", "--scene", "wall", "--variant", "pipe", "--sim", "icarus", "--map-size", "16x8"]
    code, err = run(capsys, *argv, "--out", tmp_path / "out", "--name", "r")
    assert code == 130 and err.strip().splitlines()[-1] == "tanspace: terminated"
    assert not (tmp_path / "out").exists()
    assert signal.getsignal(signal.SIGTERM) is before  # the command's handler is put back


def test_a_killed_renders_work_folder_is_removed_by_the_next(tmp_path, capsys):
    """SIGKILL leaves the hidden work folder; the next render of that scene removes it,
    and leaves one whose writer is still running."""
    import os

    scene_dir = tmp_path / "r"
    orphan = scene_dir / ".wall.999999999.x1"  # no such process
    live = scene_dir / f".wall.{os.getppid()}.x2"
    for d in (orphan, live):
        d.mkdir(parents=True)
        (d / "rtl.png").write_bytes(b"half")
    argv = ["render", "--scene", "wall", "--variant", "pipe", "--sim", "icarus", "--map-size", "16x8"]
    code, _ = run(capsys, *argv, "--out", tmp_path, "--name", "r")
    assert code == 0
    assert sorted(p.name for p in scene_dir.iterdir()) == sorted([live.name, "wall"])


@pytest.mark.parametrize(
    "verb,variant,field",
    [
        ("synth", "pipe", "rom_addr_bits"),
        ("synth", "robust", "robust_rsqrt_addr_bits"),
        ("gate", "tbn", "rsqrt_addr_bits"),
    ],
)
def test_a_table_deeper_than_block_ram_is_refused_before_synthesis(capsys, monkeypatch, verb, variant, field):
    """A format whose table ts_rom cannot map onto ECP5 block RAM stops with a line naming
    the core and the table (Yosys's own words were a line about `$fatal`), before any tool runs."""
    from tanspace.synth import ecp5

    monkeypatch.setattr(ecp5, "synthesize", lambda *a, **k: pytest.fail("synthesis ran"))
    depth = 1 << (ecp5.ROM_MAX_ADDR_BITS + 1)
    code, err = run(capsys, verb, "--variant", variant, "--spec", f"{field}={ecp5.ROM_MAX_ADDR_BITS + 1}")
    assert code == 2 and f"{variant} would read" in err and f"a table of {depth} words" in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "argv, line",
    [
        (["synth", "--jobs", "0", "--variant", "pipe"], "argument --jobs: 0: expected an integer of at least 1"),
        (["gate", "--seed", "-1", "--variant", "pipe"], "argument --seed: -1: expected a non-negative integer"),
        (["gate", "--vectors", "0", "--variant", "pipe"], "argument --vectors: 0: expected an integer of at least 1"),
        (["formal", "--depth", "0", "--variant", "pipe"], "argument --depth: 0: expected an integer of at least 1"),
        # a latency below 1 once made a proof that passed: the shell's watch window had no bits
        (
            ["formal", "--latency", "-1", "--variant", "pipe"],
            "argument --latency: -1: expected an integer of at least 1",
        ),
    ],
)
def test_a_tools_bad_number_is_a_usage_error_before_any_work(capsys, argv, line):
    """argparse's refusal (tanspace.inputs.int_at_least), as for --size and --spec: the
    usage, then one error line."""
    with pytest.raises(SystemExit) as stop:
        main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert stop.value.code == 2 and line in err[-1] and sum("error:" in ln for ln in err) == 1, err


def test_a_mutant_filter_that_matches_nothing_is_one_line(capsys):
    code, err = run(capsys, "mutants", "--only", "no such mutant")
    assert code == 2 and err.strip().splitlines() == [err.strip()], err
    assert "mutants: error: --only 'no such mutant': no mutant's name" in err


def test_docs_without_renders_is_one_line(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("unchanged")
    code, err = run(capsys, "docs", "--renders", tmp_path / "none", "--docs", tmp_path / "docs", "--readme", readme)
    assert code == 1 and "missing; run `make render` first" in err and len(err.strip().splitlines()) == 1, err
    assert readme.read_text() == "unchanged"


def test_rom_with_a_bad_spec_or_folder_is_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["rom", "--spec", "bogus", "--out", str(tmp_path / "r")])
    assert stop.value.code == 2 and "format item 'bogus'" in capsys.readouterr().err
    blocker = tmp_path / "file"
    blocker.write_text("")
    code, err = run(capsys, "rom", "--out", blocker)
    assert code == 2 and f"--out {blocker}: exists and is not a folder" in err
    code, _ = run(capsys, "rom", "--out", tmp_path / "r")
    assert code == 0 and any((tmp_path / "r").glob("*.hex"))


def test_a_sweep_into_a_folder_it_cannot_write_stops_before_it_starts(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    code, err = run(capsys, "sweep", "--quick", "--out", blocker)
    assert code == 2 and f"--out {blocker}: exists and is not a folder" in err
