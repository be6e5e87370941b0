"""The registry's roles: each names a registered core, and the report's and the
quick start's choices come from them."""

from pathlib import Path

import pytest

from tanspace.registry import DESIGNS, ROLES, role
from tanspace.render.quickstart import map_renders, mesh_render
from tanspace.render.scenes import REPORT_SCENES, SCENES, scene_for


def test_every_role_names_a_core():
    for name, (core, why) in ROLES.items():
        assert core in DESIGNS, f"role {name} names {core}, not in the registry"
        assert why, f"role {name} says nothing of why"
        assert role(name).name == core


def test_every_core_counts_its_multiplications_in_words():
    for d in DESIGNS.values():
        assert d.multiplier_terms, d.name


def test_the_report_scenes_have_their_roles():
    assert {SCENES[s].report_role for s in REPORT_SCENES} == {"exact", "pole"}
    assert SCENES[scene_for("pole")].frame_exact


def test_the_quick_start_renders_the_roles_cores():
    names = [r.name for r in map_renders()]
    assert names == [f"bricks-{role('as_drawn').name}", f"bricks-{role('pole_safe').name}"]
    assert mesh_render(Path("m")).args[-1] == role("formula9").name


def test_a_name_given_twice_in_a_registry_is_refused():
    from dataclasses import replace

    from tanspace.keyed import by_name

    pipe = DESIGNS["pipe"]
    assert list(by_name(pipe, DESIGNS["tbn"])) == ["pipe", "tbn"]
    with pytest.raises(ValueError, match="'pipe' is given twice"):
        by_name(pipe, replace(DESIGNS["tbn"], name="pipe"))


def test_registry_constructors_take_their_numbers_by_keyword():
    """A core's multipliers, latency and cycles are same-typed numbers: given by position,
    two swapped would type-check and go unseen, so the constructors refuse positions."""
    import pytest

    from tanspace import registry

    with pytest.raises(TypeError):
        registry._robust_core("x", "a core", True, 14, "terms", 35)
    with pytest.raises(TypeError):
        registry.Design("x", "f9_pipe", "a core", ("f9_pipe.v",), ("A", "N"), ("ar",))
