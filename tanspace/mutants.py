"""``make mutants``: plausible bugs, each an exact textual edit, applied one at a time
in a scratch copy of the repository; the regressions that cover the edited file run
there, and a mutant is *killed* when one of them fails. Prints the kill score and a
table of survivors. A mutant listed as equivalent cannot change any output or any
timing (the reason is given); it is run anyway, and must survive (else the claim is
wrong and the run fails).

Checks: ``sim:<core>`` the core's cocotb regression on Icarus at the default formats
(``make sim``), ``sim:<core>:narrow`` at the narrow ones, ``pytest:<path>`` a test
file or one test (a pytest node id), ``formal:<core>:<task>`` a stream proof
(tanspace/formal.py).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from tanspace.model.spec import DEFAULT_NAME

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutant:
    name: str
    path: str  # relative to the repository
    old: str  # must occur exactly once
    new: str
    checks: tuple[str, ...]
    equivalent: str = ""  # why it cannot change any output or timing


MUTANTS: tuple[Mutant, ...] = (
    # ---- shared blocks ----------------------------------------------------------------------
    Mutant(
        "narrow: truncate instead of round",
        "hdl/ts_narrow.v",
        "t1 = {t[T_W-1], t} + {{T_W{1'b0}}, 1'b1};",
        "t1 = {t[T_W-1], t} + {{T_W{1'b0}}, 1'b0};",
        ("sim:pipe",),
    ),
    Mutant(
        "narrow: saturation ends swapped",
        "hdl/ts_sat.vh",
        "else if (negative) ts_saturate",
        "else if (!negative) ts_saturate",
        ("sim:pipe",),
    ),
    Mutant(
        "narrow: range check blind to the rounding's carry (the range's ends)",
        "hdl/ts_narrow.v",
        "wire fits = (hi_zero_q & ~lo_ones_q) | hi_ones_q | (hi_minus_2_q & lo_ones_q);",
        "wire fits = hi_zero_q | hi_ones_q;",
        ("pytest:tests/test_blocks.py::test_ts_narrow",),
    ),
    Mutant(
        "rnd_sat (fig2): no rounding bias",
        "hdl/ts_rnd_sat.v",
        "                q = biased[SUM_W-1:SHIFT];\n                // in range",
        "                q = {din[IN_W-1], din} >>> SHIFT;\n                // in range",
        ("sim:fig2",),
    ),
    Mutant(
        "add: subtract becomes add",
        "hdl/f9_sums.v",
        "ts_add #(.W(PW + 1), .SUB(1)) u_dx",
        "ts_add #(.W(PW + 1), .SUB(0)) u_dx",
        ("sim:pipe",),
    ),
    Mutant(
        "ar_addr: |Ny| as ones' complement",
        "hdl/f9_ar_addr.v",
        ".din(inv + {{(W - 1) {1'b0}}, sign}), .dout(mag)",
        ".din(inv), .dout(mag)",
        ("sim:pipe",),
    ),
    # ---- the shell and its FIFO ---------------------------------------------------------------
    Mutant(
        "shell: credit one short (needless stall)",
        "hdl/ts_shell.v",
        "wire ready_d = ~skid_valid_d & ~full_d;",
        "wire ready_d = ~skid_valid_d & ~full_d & ~near_d;",
        ("sim:pipe",),
    ),
    Mutant(
        "shell: credit ignored (FIFO overrun)",
        "hdl/ts_shell.v",
        "wire ready_d = ~skid_valid_d & ~full_d;",
        "wire ready_d = ~skid_valid_d;",
        ("sim:pipe", "formal:pipe:contract"),
    ),
    Mutant(
        "shell: skid bypassed",
        "hdl/ts_shell.v",
        "ops_q <= skid_valid_q ? skid_q : in_data;",
        "ops_q <= in_data;",
        ("sim:fig2",),
    ),
    Mutant(
        "shell: skid data not held",
        "hdl/ts_shell.v",
        "if (!skid_valid_q) skid_q <= in_data;",
        "skid_q <= in_data;",
        ("sim:fig2",),
    ),
    Mutant(
        "shell: reset shifts the valid bits (one-cycle reset leaves them)",
        "hdl/ts_shell.v",
        "if (rst) valid_q <= {STAGES{1'b0}};",
        "if (rst) valid_q <= {valid_q[STAGES-1:1], 1'b0};",
        ("sim:pipe",),
    ),
    Mutant(
        "shell: phase reset to 0 (first vector late)",
        "hdl/ts_shell.v",
        "phase_q <= LAST;  // the first vector",
        "phase_q <= 3'd0;  // the first vector",
        ("formal:fig2:rate",),
    ),
    Mutant(
        "shell: skid ignores the phase",
        "hdl/ts_shell.v",
        "wire            skid_valid_d = ~take & op_valid;",
        "wire            skid_valid_d = 1'b0;",
        ("sim:fig2",),
    ),
    Mutant(
        "fifo: bypass past a word still on its way from the memory",
        "hdl/ts_fifo.v",
        "wire bypass_ok_d = empty_q & ~mem_wr & ~rd_valid_q & ~v_d[3];",
        "wire bypass_ok_d = empty_q & ~mem_wr & ~v_d[3];",
        ("sim:pipe",),
    ),
    Mutant(
        "fifo: read issued without room",
        "hdl/ts_fifo.v",
        "wire issue = ~mem_empty & ~v_q[3] & ~(v_q[2] & in_flight) & ~(v_q[1] & rd_valid_q & land_valid_q);",
        "wire issue = ~mem_empty & ~v_q[3];",
        ("sim:pipe",),
    ),
    Mutant(
        "fifo: head refilled from the ring's tail",
        "hdl/ts_fifo.v",
        "if (from_ring) head_q <= ring_q[ring_head_q];",
        "if (from_ring) head_q <= ring_q[ring_tail_q];",
        ("sim:pipe",),
    ),
    Mutant(
        "fifo: the ring wraps after four places, not three",
        "hdl/ts_fifo.v",
        "ring_next = (p == RING_LAST) ? 2'd0 : p + 2'd1;",
        "ring_next = p + 2'd1;",
        ("sim:pipe",),
    ),
    Mutant(
        "fifo: head free on out_ready alone",
        "hdl/ts_fifo.v",
        "wire head_free = ~v_q[0] | pop;",
        "wire head_free = ~v_q[0] | out_ready;",
        ("sim:pipe",),
        equivalent="pop is v_q[0] & out_ready, so ~v_q[0] | pop equals ~v_q[0] | out_ready",
    ),
    # ---- the cores (each mutant edits one core's file, so its label and runs name that core) ---------
    Mutant(
        "pipe: A_R one stage late",
        "hdl/f9_pipe.v",
        ".DEPTH(L_DY - L_AR)) u_ar_dy",
        ".DEPTH(L_DY - L_AR + 1)) u_ar_dy",
        ("sim:pipe",),
    ),
    Mutant(
        "pipe: A'z one stage early",
        "hdl/f9_pipe.v",
        ".DEPTH(L_RES - L_AN)) u_az_res",
        ".DEPTH(L_RES - L_AN - 1)) u_az_res",
        ("sim:pipe",),
    ),
    Mutant(
        "pipe: operands swapped in Ax*Nz",
        "hdl/f9_pipe.v",
        "u_mul4 (.clk(clk), .en(en), .a(ax), .b(nz), .p(p4));",
        "u_mul4 (.clk(clk), .en(en), .a(az), .b(nz), .p(p4));",
        ("sim:pipe",),
    ),
    Mutant(
        "fig2: MUL5 takes dy in C2",
        "hdl/f9_fig2.v",
        "                mx1 = dx_q;",
        "                mx1 = dy_q;",
        ("sim:fig2",),
    ),
    Mutant(
        "fig2: A'x latched in C3",
        "hdl/f9_fig2.v",
        "                2'd2: ax_q <= prod_d;",
        "                2'd3: ax_q <= prod_d;",
        ("sim:fig2",),
    ),
    Mutant(
        "fig2_ii2: dx's subtraction reversed",
        "hdl/f9_fig2_ii2.v",
        ".ax_nz(mul4), .az_nx(mul5)",
        ".ax_nz(mul5), .az_nx(mul4)",
        ("sim:fig2_ii2",),
    ),
    Mutant(
        "robust: no pole fallback for d_x",
        "hdl/f9_robust.v",
        "dx_f_q <= pole_q ? {{3{ax_m[W-1]}}, ax_m, {FI{1'b0}}} : dx_m;",
        "dx_f_q <= dx_m;",
        ("sim:robust",),
    ),
    Mutant(
        "robust: no pole fallback for 1/c",
        "hdl/f9_robust.v",
        "yc_q <= pole_rc ? {1'b1, {FR{1'b0}}} : y_c;",
        "yc_q <= y_c;",
        ("sim:robust",),
    ),
    Mutant(
        "axis swap: Ny not swapped",
        "hdl/f9_axis_swap.v",
        "assign dout[4*W+:W] = axis_z ? din[5*W+:W] : din[4*W+:W];",
        "assign dout[4*W+:W] = din[4*W+:W];",
        ("sim:robust",),
    ),
    Mutant(
        "rsqrt: Newton constant 3 - 1 LSB",
        "hdl/ts_rsqrt.v",
        "localparam [H_W-1:0] THREE = 3 << FN;",
        "localparam [H_W-1:0] THREE = (3 << FN) - 1;",
        ("sim:tbn",),
    ),
    # ---- the table generators (RTL and model read the same image: only the table tests see these) ----
    Mutant(
        "rom: minimax as the arithmetic mean",
        "model/rom.py",
        "return 2.0 * flo * fhi / (flo + fhi)",
        "return 0.5 * (flo + fhi)",
        ("pytest:tests/test_rom.py",),
    ),
    Mutant(
        "rom: A_R's midpoint a quarter off",
        "model/rom.py",
        "mid = (k + 0.5) / (1 << r)",
        "mid = (k + 0.25) / (1 << r)",
        ("pytest:tests/test_rom.py",),
    ),
    Mutant(
        "rom: top interval not clamped below the pole",
        "model/rom.py",
        "hi_q = np.minimum(hi_q, (1 << fi) - 1)",
        "hi_q = np.minimum(hi_q, (1 << fi) - 2)",
        ("pytest:tests/test_rom.py",),
    ),
    Mutant(
        "rom: rsqrt odd exponents' mantissa range",
        "model/rom.py",
        "base = 1.0 + parity",
        "base = 1.0 + 2.0 * parity",
        ("pytest:tests/test_rom.py",),
    ),
    Mutant(
        "precise: the first-order 1/|N| adds e/2 instead of taking it off",
        "hdl/f9_robust.v",
        "ts_add #(.W(WR + 1), .SUB(1)) u_ycn",
        "ts_add #(.W(WR + 1), .SUB(0)) u_ycn",
        ("sim:precise",),
    ),
    Mutant(
        "rsqrt (linear): the slope's product scaled one bit short",
        "hdl/ts_rsqrt.v",
        ".IN_W(SL_W + D + 1), .SHIFT(D + 4)",
        ".IN_W(SL_W + D + 1), .SHIFT(D + 3)",
        ("pytest:tests/test_blocks.py::test_ts_rsqrt",),
    ),
    # ---- the classes an independent list of bugs got through (each caught by its own test) --------
    Mutant(
        "ar_addr: a narrow input's address one entry off (W < 12 only)",
        "hdl/f9_ar_addr.v",
        "{mag_all[FI-1:0], {(R - FI) {1'b0}}}",
        "{mag_all[FI-1:0], {(R - FI - 1) {1'b0}}, 1'b1}",
        ("pytest:tests/test_formats.py",),
    ),
    Mutant(
        "mul (ECP5 only): fig2's combinational products registered",
        "hdl/ts_mul.v",
        'localparam REG = (REGISTERED != 0) ? "CLK0" : "NONE";',
        'localparam REG = "CLK0";',
        ("pytest:tests/test_gate.py::test_netlist_matches_the_model[fig2]",),
    ),
    Mutant(
        "render: a vector counted wrong only when every field differs",
        "tanspace/render/run.py",
        "bad = (res.outputs != expect).any(1)",
        "bad = (res.outputs != expect).all(1)",
        ("pytest:tests/test_render.py::test_a_render_with_one_wrong_field_fails_and_names_the_pixel",),
    ),
    Mutant(
        "rsqrt: the exponent's parity ignores an odd X_FRAC",
        "hdl/ts_rsqrt.v",
        "wire parity_d = p[0] ^ X_FRAC[0];",
        "wire parity_d = p[0];",
        ("pytest:tests/test_blocks.py::test_ts_rsqrt",),
    ),
    Mutant(
        "mulw (limb split): a shifted limb product one bit short",
        "hdl/ts_mulw.v",
        "assign terms[(i+NA*j)*P_W+:P_W] = {t_ext[P_W-SH-1:0], {SH{1'b0}}};",
        "assign terms[(i+NA*j)*P_W+:P_W] = {t_ext[P_W-SH:0], {(SH - 1) {1'b0}}};",
        ("pytest:tests/test_blocks.py::test_ts_mulw", "pytest:tests/test_formats.py"),
    ),
    Mutant(
        "delay: the line shifts with en low",
        "hdl/ts_delay.v",
        "                if (en) begin\n                    line_q[0] <= din;",
        "                begin\n                    line_q[0] <= din;",
        ("pytest:tests/test_blocks.py::test_ts_delay_holds_while_disabled",),
    ),
    Mutant(
        "fifo: a bank's read address left out of the reset (X words)",
        "hdl/ts_fifo.v",
        "if (rst) raddr_q <= {BANK_AW{1'b0}};\n                else if (issue)",
        "if (issue)",
        ("pytest:tests/test_blocks.py::test_ts_fifo_order_under_credit",),
    ),
    # ---- the float references (every accuracy figure is measured against them) ----
    Mutant(
        "reference: exact A_R as 1/sqrt(1 - y*y), cancelling at the pole",
        "model/rom.py",
        "return 1.0 / np.sqrt((1.0 - y) * (1.0 + y))",
        "return 1.0 / np.sqrt(1.0 - y * y)",
        ("pytest:tests/test_f9_float.py",),
    ),
    Mutant(
        "reference: the implied frame's c as sqrt(1 - Ny^2), cancelling at the pole",
        "model/f9.py",
        "c = np.sqrt(nx * nx + nz * nz)",
        "c = np.sqrt(1 - ny * ny)",
        ("pytest:tests/test_f9_float.py",),
    ),
    # ---- the mesh frames and the camera (the truth of every mesh figure rests on them) ----
    Mutant(
        "mikktspace: the handedness reversed everywhere",
        "tanspace/mesh/mikktspace.py",
        "sign = np.where(orient_out, F32(1.0), F32(-1.0))",
        "sign = np.where(orient_out, F32(-1.0), F32(1.0))",
        ("pytest:tests/test_mesh.py::test_bitangent_follows_dp_dv",),
    ),
    Mutant(
        "frames: the decode's bitangent reversed (B = -sign N x T)",
        "tanspace/mesh/frames.py",
        "return t, sign * rows.cross(n, t), n",
        "return t, -sign * rows.cross(n, t), n",
        ("pytest:tests/test_mesh.py::test_bitangent_follows_dp_dv",),
    ),
    Mutant(
        "mikktspace: a zero-UV-area triangle's corners keep no group (a default frame, not their neighbours')",
        "tanspace/mesh/mikktspace.py",
        "            group[cu] = c\n",
        "            group[cu] = -1 if gwa[u] else c\n",
        ("pytest:tests/test_mesh.py::test_zero_uv_triangle_reached_takes_its_neighbours_tangent",),
    ),
    Mutant(
        "mikktspace: corners weighted by their raw angle, not the one in the normal's plane",
        "tanspace/mesh/mikktspace.py",
        "e1 = _project(n_i, gp[ts, (cs + 1) % 3] - p_i)",
        "e1 = _normalize(gp[ts, (cs + 1) % 3] - p_i)",
        ("pytest:tests/test_mikktspace.py::test_frames_match_blender_corner_by_corner",),
    ),
    Mutant(
        "camera: the ray's barycentrics handed to the wrong vertices",
        "tanspace/mesh/camera.py",
        "bary = np.stack([1.0 - b1 - b2, b1, b2], axis=1)",
        "bary = np.stack([b1, b2, 1.0 - b1 - b2], axis=1)",
        ("pytest:tests/test_mesh.py::test_shaded_points_lie_on_their_pixels_rays",),
    ),
    # ---- the re-bake and the loaders: each class has a test asset with the feature ----
    Mutant(
        "gltf: the normal map's UV set taken as 0 whatever texCoord says",
        "tanspace/mesh/load.py",
        'coord = getattr(attrs, f"TEXCOORD_{material[1]}", None)',
        'coord = getattr(attrs, "TEXCOORD_0", None)',
        ("pytest:tests/test_mesh.py::test_a_normal_map_on_texcoord_1_reads_that_set",),
    ),
    Mutant(
        "gltf: the winding flip follows the node's own matrix, not its world matrix",
        "tanspace/mesh/load.py",
        "if np.linalg.det(world[:3, :3]) < 0:",
        "if np.linalg.det(_node_matrix(node)[:3, :3]) < 0:",
        ("pytest:tests/test_mesh.py::test_a_mirroring_parent_node_flips_the_winding",),
    ),
    Mutant(
        "rebake: the conflict threshold taken in radians",
        "tanspace/mesh/rebake.py",
        "cos_max = np.cos(np.radians(CONFLICT_DEG))",
        "cos_max = np.cos(CONFLICT_DEG)",
        ("pytest:tests/test_mesh.py::test_the_lopsided_meshs_conflicts_are_a_few_degrees",),
    ),
    Mutant(
        "rebake: the gutter a ring short",
        "tanspace/mesh/rebake.py",
        "axis, cov2, GUTTER)",
        "axis, cov2, GUTTER - 1)",
        ("pytest:tests/test_mesh.py::test_the_gutter_is_gutter_rings_deep",),
    ),
    Mutant(
        "rebake: a texel only mirrored triangles cover stored unflipped",
        "tanspace/mesh/rebake.py",
        "val[flip, 0] *= -1.0",
        "val[flip, 0] *= 1.0",
        ("pytest:tests/test_mesh.py::test_a_texel_only_mirrored_triangles_cover_stores_the_flipped_value",),
    ),
    Mutant(
        "rebake: the footprint bound halved",
        "tanspace/mesh/rebake.py",
        "bound = 2.0 * e / (rows.norm(r) + q_norm) + filtering",
        "bound = (2.0 * e / (rows.norm(r) + q_norm) + filtering) / 2",
        ("pytest:tests/test_mesh.py::test_rebaked_map_shades_within_the_derived_bounds",),
    ),
    Mutant(
        "mesh scene: the axis bit read from the tap with x and y swapped",
        "tanspace/mesh/scene.py",
        "near = np.rint(fy).astype(np.int64) * 2 + np.rint(fx).astype(np.int64)",
        "near = np.rint(fx).astype(np.int64) * 2 + np.rint(fy).astype(np.int64)",
        ("pytest:tests/test_mesh.py::test_the_axis_bit_is_the_nearest_texels",),
    ),
    Mutant(
        "asset: a re-bake recognised by the mesh's file name, not its content",
        "tanspace/mesh/asset.py",
        'if man.get("mesh_sha1") != asset.digest:',
        'if man.get("mesh") != asset.mesh.path.name:',
        ("pytest:tests/test_mesh.py::test_a_rebake_is_for_the_file_whose_content_it_was_made_from",),
    ),
    # ---- the silicon and report figures' rules ----
    Mutant(
        "synth: Fmax from the fastest placement seed",
        "tanspace/synth/ecp5.py",
        "return min(runs, key=lambda r: r[0])",
        "return max(runs, key=lambda r: r[0])",
        ("pytest:tests/test_ecp5.py::test_fmax_is_the_slowest_placement_seeds",),
    ),
    Mutant(
        "synth: the block-RAM depth rule one word short at its boundary",
        "tanspace/synth/ecp5.py",
        "return _deepest_table(design, spec) <= ROM_MAX_ADDR_BITS",
        "return _deepest_table(design, spec) < ROM_MAX_ADDR_BITS",
        ("pytest:tests/test_ecp5.py::test_the_block_ram_depth_rule_at_its_boundary",),
    ),
    Mutant(
        "cmos: the NOT gates left out of the count",
        "tanspace/synth/cmos.py",
        'CMOS_CELLS = {"nand": "$_NAND_", "nor": "$_NOR_", "inv": "$_NOT_", "ff": "$_DFF_P_"}',
        'CMOS_CELLS = {"nand": "$_NAND_", "nor": "$_NOR_", "ff": "$_DFF_P_"}',
        ("pytest:tests/test_ecp5.py::test_the_cmos_count_prices_every_cell_it_counts",),
    ),
    Mutant(
        "cost: Pareto dominance strict in every column (ties never dominate)",
        "tanspace/report/cost.py",
        "dominated = ((others <= points[i]).all(1) & (others < points[i]).any(1)).any()",
        "dominated = (others < points[i]).all(1).any()",
        ("pytest:tests/test_report.py::test_pareto_dominance_with_ties",),
    ),
    Mutant(
        "registry: precise's sweep varies the table it does not read",
        "tanspace/registry.py",
        'sweep=("rsqrt_addr_bits",) if fine else ("robust_rsqrt_addr_bits",),',
        'sweep=("robust_rsqrt_addr_bits",),',
        ("pytest:tests/test_report.py::test_every_swept_field_changes_its_core",),
    ),
    # ---- the sideband and the AXI4-Stream face -------------------------------------------------
    Mutant(
        "shell: the sideband leaves a stage early (line one register short)",
        "hdl/ts_shell.v",
        "side_res_q <= side_line_q[LINE_W-SIDE_W+:SIDE_W];",
        "side_res_q <= side_line_q[LINE_W-2*SIDE_W+:SIDE_W];",
        ("formal:pipe:sideband", "pytest:tb/test_axis.py::test_axis_rtl[pipe-full-icarus]"),
    ),
    Mutant(
        "shell: the sideband's skid not held",
        "hdl/ts_shell.v",
        "if (!skid_valid_q) side_skid_q <= in_side;",
        "side_skid_q <= in_side;",
        ("formal:fig2:sideband", "pytest:tb/test_axis.py::test_axis_rtl[fig2-full-icarus]"),
    ),
    Mutant(
        "axis: tid read from tuser's bits on the way out",
        "hdl/ts_axis.v",
        "assign m_axis_tid = out_side[ID_AT+:ID_W];",
        "assign m_axis_tid = out_side[USER_AT+:ID_W];",
        ("pytest:tb/test_axis.py::test_axis_rtl[pipe-full-icarus]",),
    ),
    Mutant(
        "axis: output lanes zero-extended",
        "hdl/ts_axis.v",
        "{{(LANE - W) {out_data[k*W+W-1]}}, out_data[k*W+:W]}",
        "{{(LANE - W) {1'b0}}, out_data[k*W+:W]}",
        ("pytest:tb/test_axis.py::test_axis_rtl[pipe-full-narrow-icarus]",),
    ),
    Mutant(
        "rom: quantiser truncates",
        "model/rom.py",
        "q = np.floor(np.asarray(v, dtype=np.float64) * (1 << frac) + 0.5)",
        "q = np.floor(np.asarray(v, dtype=np.float64) * (1 << frac))",
        ("pytest:tests/test_rom.py",),
    ),
)


class CheckBroken(RuntimeError):
    """A check ended without a verdict (exit code other than 0 or 1)."""


def scratch_copy(dest: Path) -> None:
    """The tracked files (and the generated nothing: the copy makes its own build/)."""
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    for f in files:
        src = ROOT / f
        if src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)
    # tanspace.model is model/ (pyproject's package-dir); the venv's editable install
    # maps it to the checkout, so the copy links it where Python looks first
    (dest / "tanspace" / "model").symlink_to("../model")


def apply(m: Mutant, tree: Path) -> None:
    path = tree / m.path
    text = path.read_text()
    n = text.count(m.old)
    if n != 1:
        raise SystemExit(f"mutants: {m.name}: the edit's text occurs {n} times in {m.path}, expected once")
    path.write_text(text.replace(m.old, m.new))


def run_check(check: str, tree: Path, log) -> bool:
    """True when the check passes (the mutant survives it)."""
    kind, _, rest = check.partition(":")
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    blender = ROOT / ".venv-blender" / "bin" / "python"  # not in the scratch copy (untracked)
    if "TS_BLENDER_PYTHON" not in env and blender.is_file():
        env["TS_BLENDER_PYTHON"] = str(blender)
    env["TS_REQUIRE_BLENDER"] = "1"  # a Blender comparison that skips would let its mutant live
    if kind == "sim":
        variant, _, spec = rest.partition(":")
        env.update(SIM="icarus", VARIANT=variant, SPEC=spec or DEFAULT_NAME, SEED="")
        cmd = [sys.executable, "-m", "tanspace.cli", "sim"]
    elif kind == "pytest":
        cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", rest]
    elif kind == "formal":
        variant, _, task = rest.partition(":")
        cmd = [sys.executable, "-m", "tanspace.cli", "formal", "--variant", variant, "--task", task]
    else:
        raise SystemExit(f"mutants: unknown check {check!r}")
    res = subprocess.run(cmd, cwd=tree, env=env, stdout=log, stderr=subprocess.STDOUT)
    if res.returncode not in (0, 1):
        # not a verdict on the mutant: a tool or the run itself broke
        raise CheckBroken(f"{check} exited with {res.returncode} (see {log.name})")
    return res.returncode == 0


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--only", help="run the mutants whose name contains this text")
    ap.add_argument("--list", action="store_true", help="list the mutants and stop")


def run(args: argparse.Namespace) -> int:
    mutants = [m for m in MUTANTS if not args.only or args.only in m.name]
    if not mutants:
        print(
            f"mutants: error: --only {args.only!r}: no mutant's name contains it (--list lists them)", file=sys.stderr
        )
        return 2
    if args.list:
        for m in mutants:
            print(f"{m.name:60s} {m.path:22s} {', '.join(m.checks)}{'  (equivalent)' if m.equivalent else ''}")
        return 0
    logs = ROOT / "build" / "mutants"
    logs.mkdir(parents=True, exist_ok=True)
    survivors, wrong_equivalents, killed = [], [], 0
    with tempfile.TemporaryDirectory(prefix="tanspace-mutants-") as tmp:
        base = Path(tmp) / "base"
        scratch_copy(base)
        for i, m in enumerate(mutants, 1):
            tree = Path(tmp) / f"m{i}"
            shutil.copytree(base, tree, symlinks=True)
            apply(m, tree)
            t0 = time.monotonic()
            with open(logs / f"{i:02d}.log", "w") as log:
                log.write(f"{m.name}\n{m.path}: {m.old!r} -> {m.new!r}\n\n")
                log.flush()
                try:
                    by = next((c for c in m.checks if not run_check(c, tree, log)), None)
                except CheckBroken as exc:
                    print(f"mutants: error: mutant {i} ({m.name}): {exc}", file=sys.stderr)
                    return 3
            took = time.monotonic() - t0
            if by:
                killed += 1
                verdict = f"killed by {by}"
                if m.equivalent:
                    wrong_equivalents.append(m)
                    verdict += " (listed as equivalent: the claim is wrong)"
            else:
                verdict = "survived" + (" (equivalent)" if m.equivalent else "")
                if not m.equivalent:
                    survivors.append(m)
            print(f"mutant {i:2d}/{len(mutants)} {m.name:58s} {verdict} ({took:.0f} s)", flush=True)
            shutil.rmtree(tree)
    equivalent = [m for m in mutants if m.equivalent and m not in wrong_equivalents]
    live = len(mutants) - len(equivalent)
    print(
        f"\nkill score: {killed} of {live} non-equivalent mutants ({100.0 * killed / max(live, 1):.0f}%); "
        f"{len(equivalent)} equivalent; logs in {logs.relative_to(ROOT)}/"
    )
    if survivors:
        print("\n| survivor | file | checks |\n|---|---|---|")
        for m in survivors:
            print(f"| {m.name} | {m.path} | {', '.join(m.checks)} |")
    for m in equivalent:
        print(f"equivalent: {m.name}: {m.equivalent}")
    return 1 if survivors or wrong_equivalents else 0
