"""A checkout under a path with a space: Verilator cannot build there, and every tool
says so in one line (the map renders fall back to Icarus, the regression stops)."""

import importlib.util
from pathlib import Path

import pytest

from tanspace import cli
from tanspace.sim import generated, toolchain

# the repository's own conftest.py (tests/conftest.py is the one `import conftest` finds)
_SPEC = importlib.util.spec_from_file_location("root_conftest", generated.ROOT / "conftest.py")
root_conftest = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(root_conftest)


@pytest.fixture
def spaced_build(monkeypatch, tmp_path):
    spaced = tmp_path / "my clone"
    monkeypatch.setattr(generated, "BUILD", spaced / "build")
    monkeypatch.setattr(cli, "_FALLBACKS_SAID", set())
    return spaced


def test_verilator_refuses_a_build_folder_with_a_space(spaced_build):
    with pytest.raises(toolchain.SpacedPathError, match=r"path with a space \(the build folder: .*my clone/build\)"):
        toolchain.use_verilator()


def test_the_check_warns_and_goes_on(spaced_build, capsys):
    assert toolchain.main(["--check"]) == 0
    out = capsys.readouterr().out
    assert "toolchain: icarus" in out
    assert "warning: Verilator cannot build under a path with a space" in out and "`make test` cannot run here" in out


def test_auto_falls_back_to_icarus_and_says_why_once(spaced_build, capsys):
    assert [cli.pick_sim("auto") for _ in range(3)] == ["icarus"] * 3
    err = capsys.readouterr().err.splitlines()
    said = [line for line in err if line.startswith("--sim auto:")]
    assert len(said) == 1 and "path with a space" in said[0] and said[0].endswith("running on Icarus")
    assert cli.pick_sim("verilator") == "verilator"  # an explicit choice is not overridden


def test_the_regression_stops_in_one_line(spaced_build):
    class Config:  # the controller's: no workerinput
        pass

    with pytest.raises(pytest.exit.Exception, match=r"Verilator cannot build under a path with a space") as exc:
        root_conftest.pytest_configure(Config())
    assert exc.value.returncode == pytest.ExitCode.USAGE_ERROR


def test_a_plain_checkout_passes(monkeypatch):
    monkeypatch.setattr(generated, "BUILD", Path("/tmp/plain/tanspace/build"))

    class Config:
        pass

    root_conftest.pytest_configure(Config())


@pytest.mark.sim
@pytest.mark.parametrize("split", [False, True])
def test_verilator_builds_are_one_file(tmp_path, split):
    """tbn is large enough for Verilator to split its C++, and a split build compiles
    against two precompiled headers of 80-100 MB each: every build here asks for one
    file (VERILATOR_BUILD_ARGS). Verilated both ways, so the check can fail."""
    import subprocess

    from tanspace.model.spec import parse_spec
    from tanspace.registry import get_design
    from tanspace.sim.build import hdl_params

    toolchain.use_verilator()
    design, spec = get_design("tbn"), parse_spec("default")
    _, inc_dir = generated.generated(spec)
    # as cocotb-test verilates a bench: every signal public, which is what makes tbn split
    cmd = [
        "verilator",
        "--cc",
        "--vpi",
        "--public-flat-rw",
        "-Wno-fatal",
        "-Mdir",
        str(tmp_path),
        "--top-module",
        design.top,
    ]
    cmd += [] if split else list(toolchain.VERILATOR_BUILD_ARGS)
    cmd += [f"-I{inc_dir}", f"-I{generated.HDL}", *(f"-G{k}={v}" for k, v in hdl_params(design, spec).items())]
    subprocess.run([*cmd, *(str(generated.HDL / f) for f in design.sources)], check=True, capture_output=True)
    classes = next(tmp_path.glob("*_classes.mk")).read_text()
    assert f"VM_PARALLEL_BUILDS = {int(split)}" in classes
