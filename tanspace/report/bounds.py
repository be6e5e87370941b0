"""The derived error bounds as the table ``tanspace bounds`` prints and the README holds."""

from __future__ import annotations

from tanspace.model.spec import Spec


def bounds_text(spec: Spec) -> str:
    """The derived error bounds of the formula (9) model per |Ny| band, as a Markdown table."""
    from tanspace.model.bounds import f9_band_bounds, rsqrt_newton_delta
    from tanspace.model.metrics import BANDS, band_label

    lines = [
        f"Error bounds of the bit-exact formula (9) model, unit vectors ({spec.describe()})",
        "datapath: against float formula (9) with the same quantised ROM; total: against exact A_R",
        "| abs(Ny) | datapath x LSB | datapath y LSB | datapath deg | ROM eps | total x LSB | total deg |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in f9_band_bounds(spec, BANDS):
        lines.append(
            f"| {band_label(row['lo'], row['hi'])} | {row['datapath_x_lsb']:.3f} | {row['datapath_y_lsb']:.3f} "
            f"| {row['datapath_deg']:.4f} | {row['rom_eps_max']:.3g} | {row['total_x_lsb']:.1f} "
            f"| {row['total_deg']:.3g} |"
        )
    lines.append(f"rsqrt with one Newton step: worst relative error {rsqrt_newton_delta(spec):.3g} (exhaustive)")
    return "\n".join(lines)
