"""Renders: a small run through the RTL on both simulators, its statistics
recomputed from the written images; and one test per kind of bad input."""

import json

import numpy as np
import pytest
from PIL import Image

from tanspace.cli import main
from tanspace.maps import MapError, default_map, load_normal_map, write_png16
from tanspace.render.shade import image_stats


def _encode8(n):
    return np.rint((n + 1) / 2 * 255).astype(np.uint8)


@pytest.mark.sim
@pytest.mark.parametrize("sim", ["icarus", "verilator"])
def test_small_render_through_rtl(tmp_path, sim):
    code = main(
        [
            "render",
            "--scene",
            "all",
            "--variant",
            "pipe",
            "--sim",
            sim,
            "--size",
            "64x48",
            "--map-size",
            "40x24",
            "--out",
            str(tmp_path),
            "--name",
            "t",
        ]
    )
    assert code == 0
    for scene in ("sphere", "wall", "floor"):
        d = tmp_path / "t" / scene
        stats = json.loads((d / "stats.json").read_text())
        rtl = np.asarray(Image.open(d / "rtl.png"))
        ref = np.asarray(Image.open(d / "truth.png"))
        # the map scenes' frames are orthonormal and exact: float TBN is the truth there
        np.testing.assert_equal(np.asarray(Image.open(d / "tbn_float.png")), ref)
        mask = np.asarray(Image.open(d / "mask.png")).astype(bool)
        assert stats["mismatches"] == 0
        assert stats["pixels"] == int(mask.sum()) and stats["vectors"] == 2 * stats["pixels"]
        assert (stats["width"], stats["height"]) == (rtl.shape[1], rtl.shape[0])
        if scene != "sphere":  # one texel per pixel: the whole (non-square) map
            assert rtl.shape[:2] == (24, 40) and mask.all()
        again = image_stats(rtl, ref, mask)
        for key in ("max_abs_lsb", "mean_abs_lsb", "frac_gt_1lsb"):
            assert again[key] == pytest.approx(stats[key], abs=1e-12), key
        assert again["psnr_db"] == stats["psnr_db"] or again["psnr_db"] == pytest.approx(stats["psnr_db"])
        for name in ("f9_float", "tbn_fixed", "diff", "compare"):
            assert (d / f"{name}.png").stat().st_size > 0
        assert "| psnr_db |" in (d / "stats.md").read_text()
    # the paper's method loses the map on the floor, not on the wall
    wall = json.loads((tmp_path / "t" / "wall" / "stats.json").read_text())
    floor = json.loads((tmp_path / "t" / "floor" / "stats.json").read_text())
    assert wall["max_abs_lsb"] <= 2 < floor["max_abs_lsb"]


@pytest.mark.sim
def test_bands_in_parallel_change_nothing(tmp_path, monkeypatch):
    """Many small bands, two computed at once and finishing out of order, give the
    images and statistics of a single band."""
    import tanspace.render.run as run

    args = ["render", "--scene", "sphere", "--variant", "fig2", "--sim", "icarus", "--size", "40x36"]
    timing = {"wall_s", "pixels_per_s", "rtl_sim_s", "rtl_cycles"}  # each band's run fills its own pipeline
    results = {}
    for band_pixels in (1 << 20, 90):
        monkeypatch.setattr(run, "BAND_PIXELS", band_pixels)
        assert main([*args, "--out", str(tmp_path), "--name", str(band_pixels)]) == 0
        d = tmp_path / str(band_pixels) / "sphere"
        stats = {k: v for k, v in json.loads((d / "stats.json").read_text()).items() if k not in timing}
        images = {n: np.asarray(Image.open(d / f"{n}.png")) for n in (*run.IMAGES, "mask")}
        results[band_pixels] = stats, images
    (one_stats, one_images), (many_stats, many_images) = results[1 << 20], results[90]
    assert many_stats.pop("mean_ang_deg") == pytest.approx(one_stats.pop("mean_ang_deg"), rel=1e-12)  # summed by band
    assert many_stats == one_stats
    for name, img in one_images.items():
        np.testing.assert_equal(many_images[name], img, err_msg=name)


@pytest.mark.sim
def test_a_render_with_one_wrong_field_fails_and_names_the_pixel(tmp_path, capsys, monkeypatch):
    """One RTL output off by one LSB in one field (A'y of the 7th vector, a pixel's H)
    fails the render with exit 1, naming the pixel, the vector and the field."""
    from tanspace.sim.batch import BatchSim

    real = BatchSim.run

    def one_wrong(*args, **kwargs):
        res = real(*args, **kwargs)
        res.outputs[7, 1] += 1
        return res

    monkeypatch.setattr(BatchSim, "run", one_wrong)
    args = ["render", "--scene", "wall", "--variant", "pipe", "--sim", "verilator", "--map-size", "16x8"]
    code = main([*args, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 1
    assert "1 of 256 RTL outputs differ" in err
    assert "vector 7, pixel (row 0, column 3), its H, A'y" in err


def _render_error(tmp_path, capsys, *args):
    code = main(["render", "--scene", "wall", "--out", str(tmp_path / "r"), *args])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert not (tmp_path / "r").exists()
    return err[-1]


def test_corrupt_png(tmp_path, capsys):
    path = tmp_path / "broken.png"
    img = tmp_path / "ok.png"
    Image.fromarray(_encode8(default_map(16, 16))).save(img)
    path.write_bytes(img.read_bytes()[:60])
    msg = _render_error(tmp_path, capsys, "--normal-map", str(path))
    assert "broken.png" in msg and ("corrupt" in msg or "not an image" in msg)


def test_not_an_image(tmp_path, capsys):
    path = tmp_path / "notes.png"
    path.write_text("this is text\n")
    assert "not an image" in _render_error(tmp_path, capsys, "--normal-map", str(path))


def test_alpha_only_map(tmp_path, capsys):
    rgba = np.zeros((8, 8, 4), dtype=np.uint8)
    rgba[..., 3] = np.arange(64).reshape(8, 8)
    path = tmp_path / "alpha.png"
    Image.fromarray(rgba).save(path)
    assert "only varying channel is alpha" in _render_error(tmp_path, capsys, "--normal-map", str(path))
    la = tmp_path / "la.png"
    grey_alpha = np.stack([np.arange(64, dtype=np.uint8).reshape(8, 8), rgba[..., 3]], axis=-1)
    Image.fromarray(grey_alpha, mode="LA").save(la)
    assert "grey plus alpha" in _render_error(tmp_path, capsys, "--normal-map", str(la))


def test_grey_image_as_normal_map(tmp_path, capsys):
    path = tmp_path / "grey.png"
    Image.fromarray(np.zeros((8, 8), dtype=np.uint8)).save(path)
    assert "--height" in _render_error(tmp_path, capsys, "--normal-map", str(path))


def test_missing_file_and_bad_size(tmp_path, capsys):
    assert "no such file" in _render_error(tmp_path, capsys, "--normal-map", str(tmp_path / "none.png"))
    with pytest.raises(SystemExit):
        main(["render", "--size", "12by5"])
    assert "expected WxH" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, says",
    [
        (["--view", "10,20"], "--view needs --mesh"),
        (["--camera", "ortho"], "--camera needs --mesh"),
        (["--strength", "2"], "--strength needs --height"),
        (["--normal-map", "MAP", "--map-size", "16x16"], "--map-size sizes the built-in map"),
        (["--height", "MAP", "--directx"], "--directx needs --normal-map"),
        (["--height", "MAP", "--strict-map"], "--strict-map needs --normal-map"),
    ],
)
def test_an_option_that_would_do_nothing_is_refused(tmp_path, capsys, args, says):
    path = tmp_path / "map.png"
    Image.fromarray(np.full((8, 8, 3), 128, dtype=np.uint8)).save(path)
    assert says in _render_error(tmp_path, capsys, *[str(path) if a == "MAP" else a for a in args])


def test_bad_height_strength(tmp_path, capsys):
    path = tmp_path / "h.png"
    Image.fromarray(np.zeros((8, 8), dtype=np.uint8)).save(path)
    assert "strength" in _render_error(tmp_path, capsys, "--height", str(path), "--strength", "-1")


def test_16bit_png_keeps_its_precision(tmp_path):
    n = default_map(40, 24)
    codes = np.rint((n + 1) / 2 * 65535).astype(np.uint16)
    write_png16(tmp_path / "n16.png", codes)
    back = load_normal_map(tmp_path / "n16.png")
    assert np.abs(back - n).max() < 3e-5  # 8 bits would leave about 4e-3
    flipped = load_normal_map(tmp_path / "n16.png", directx=True)
    np.testing.assert_allclose(flipped[..., 1], -back[..., 1])


@pytest.mark.parametrize(
    "h, w, kinds", [(5, 7, [0, 1, 2, 3, 4]), (37, 23, None), (9, 64, None), (6, 9, [0, 1, 2, 1, 0, 2])]
)
def test_16bit_png_with_filters(tmp_path, h, w, kinds):
    """PNG encoders pick a filter per row: Sub, Up, Average and Paeth all decode (a
    scalar encoder here, the vectorised decoder in maps.py; rows of None, Sub and Up
    only take its row-by-row path)."""
    import struct
    import zlib

    rng = np.random.default_rng(h * w)
    kinds = kinds or rng.integers(0, 5, size=h).tolist()
    img = rng.integers(0, 65536, size=(h, w, 3), dtype=np.uint16)
    img[h // 2 :, : w // 2] = 40000  # flat patches, where Paeth's ties matter
    rows = np.frombuffer(np.asarray(img, dtype=">u2").tobytes(), dtype=np.uint8).reshape(h, w * 6).astype(np.int32)
    raw, prev = b"", np.zeros(w * 6, np.int32)
    for y, kind in enumerate(kinds):
        cur, f = rows[y], np.zeros(w * 6, np.int32)
        for x in range(w * 6):
            a = cur[x - 6] if x >= 6 else 0
            b = prev[x]
            c = prev[x - 6] if x >= 6 else 0
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            pred = [0, a, b, (a + b) // 2, a if pa <= pb and pa <= pc else (b if pb <= pc else c)][kind]
            f[x] = (cur[x] - pred) & 0xFF
        raw += bytes([kind]) + f.astype(np.uint8).tobytes()
        prev = cur

    def chunk(k, d):
        return struct.pack(">I", len(d)) + k + d + struct.pack(">I", zlib.crc32(k + d) & 0xFFFFFFFF)

    png = (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 2, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )
    (tmp_path / "f.png").write_bytes(png)
    from tanspace.maps import read_png16

    np.testing.assert_equal(read_png16(tmp_path / "f.png", png), img)


def test_corrupt_16bit_png(tmp_path):
    write_png16(tmp_path / "c.png", np.zeros((4, 4, 3), np.uint16))
    data = bytearray((tmp_path / "c.png").read_bytes())
    data[45:50] = b"\xff\xff\xff\xff\xff"
    (tmp_path / "c.png").write_bytes(bytes(data))
    with pytest.raises(MapError, match="corrupt PNG"):
        load_normal_map(tmp_path / "c.png")
