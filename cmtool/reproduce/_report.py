"""The Markdown report and the figures of a reproduction."""

from __future__ import annotations

import logging
import os
import platform
from pathlib import Path
from typing import Any

import numpy as np

from .._atomic import write_text_atomic
from ..exceptions import InvalidParameterError
from ._results import LOCATION_NAMES, LOCATIONS, SENSE_NAMES, SYMBOL, ReproductionResult

__all__ = ["FIGURES", "render_report", "write_report"]

logger = logging.getLogger(__name__)

#: Figure file names: key -> (file, caption).
FIGURES = {
    ("outer_race", "co"): ("fig09_outer_co.png", "Fig. 9 analogue: outer-race defect, "
                                                 "co-rotation"),
    ("inner_race", "co"): ("fig10_inner_co.png", "Fig. 10(b) analogue: inner-race defect, "
                                                 "co-rotation"),
    ("outer_race", "counter"): ("fig11a_outer_counter.png", "Fig. 11(a) analogue: outer-race "
                                                            "defect, counter-rotation"),
    ("inner_race", "counter"): ("fig11b_inner_counter.png", "Fig. 11(b) analogue: inner-race "
                                                            "defect, counter-rotation"),
    "width": ("fig12_sr_vs_width.png", "Fig. 12 analogue: SR amplitude against defect width"),
    "load": ("fig13_sr_vs_load.png", "Fig. 13 analogue: SR amplitude against radial load"),
}

TABLE2_HEADING = "## 2. Table 2: passing frequencies"


def _mm(v: float) -> str:
    return f"{v * 1e3:g} mm"


def _row(*cells: Any) -> str:
    return "| " + " | ".join(str(c).replace("|", "/") for c in cells) + " |"


def _open_parameters(result: ReproductionResult) -> list[tuple[str, str, str]]:
    cfg, notes = result.config, result.notes
    p, b = cfg.params, cfg.bearing
    depth = ("none: deeper than the roller can drop, so the drop is the chord sagitta H_e"
             if cfg.defect_depth is None else _mm(cfg.defect_depth))
    return [
        ("roller length l", _mm(b.element_length) if b.element_length else "n/a",
         "not in the paper; from the NU1004 geometry of cmtool (enters the contact "
         "stiffness)"),
        ("contact stiffness K (one roller, both contacts in series)",
         f"{notes['contact_stiffness']:.4g} N/m^{notes['hertz_exponent']:.4g}",
         "Palmgren 8.06e4 l^(8/9) N/mm^(10/9) per contact, two in series "
         "(docs/model.md, deviation 3)"),
        ("clearance per roller", f"{b.radial_clearance / 2 * 1e6:g} um",
         "C_r = 12 um read as the total radial clearance, gap C_r/2 (docs/model.md, deviation 4)"),
        ("outer-race support stiffness / damping",
         f"{p.outer_support_stiffness:.3g} N/m / {p.outer_support_damping:g} N s/m",
         "the paper gives the outer race no support (docs/model.md, deviation 2); cmtool default"),
        ("load application", f"W on the inner race along {p.load_angle:g} rad (x), reacted "
                             "by the supported outer race", "docs/model.md, deviation 2"),
        ("measured signal", f"outer-race acceleration, {cfg.channel} direction",
         "transfer path and sensor noise off, so no casing resonance; x is the load "
         "direction"),
        ("slip / transfer path / sensor noise", f"{p.slip:g} / {p.transfer_path} / "
                                                f"{p.snr_db}", "switched off to reproduce "
                                                               "the paper's model"),
        ("defect depth H", depth, "the paper does not give H"),
        ("defect width of the validation cases", _mm(cfg.validation_width),
         "not given for Figs. 9-11; the Fig. 13 width"),
        ("defect position at t = 0", "0 rad (leading edge on the x axis)", ""),
        ("cage angle at t = 0", f"{p.cage_angle:g} rad", ""),
        ("loads of Fig. 13", ", ".join(f"{v:g}" for v in cfg.loads) + " N",
         "the paper does not give its load range"),
        ("simulated duration", f"{cfg.validation_duration:g} s (Figs. 9-11, Table 2), "
                               f"{cfg.sweep_duration:g} s (each sweep point)",
         "the paper does not give it; SR of the widest defect at twice the length differs "
         "by " + ", ".join(f"{v * 100:+.1f} %" for v in notes["sr_convergence"].values())
         + " (" + ", ".join(f"{LOCATION_NAMES[k[0]]} {k[1]}" for k in notes["sr_convergence"])
         + "): the convergence of the SR values"),
        ("start-up left out", f"{cfg.settle:g} s", "the start from static equilibrium"),
        ("output sample rate", f"{cfg.fs:g} Hz",
         f"integrator step {notes['time_step'] * 1e6:.3g} us (cmtool step rule)"),
        ("envelope spectrum", "envelope (not squared) of the full-band signal, no band-pass, "
                              "Hann window, no averaging",
         "the paper's denoising (MMF, wavelets) was for the measured signals; the "
         "simulation has no noise"),
        ("search for the fault line", "largest local maximum within +-min(5 %, 0.4 x the "
                                      "modulation frequency) of the kinematic value",
         "the window never holds a load-zone sideband"),
        ("SR amplitude", "eq. (15) on the measured signal after the start-up, no mean "
                         "removed, in m/s^2", "cmtool.dsp.sqrt_amplitude"),
        ("seed", f"{cfg.seed} (each simulation: SeedSequence([seed, index]))",
         "no effect with slip and noise off"),
    ]


def _sweep_table(sweep: Any) -> list[str]:
    name = "width [mm]" if sweep.variable == "width" else "load [N]"
    head = [name] + [f"{LOCATION_NAMES[loc]} {s}" for loc in LOCATIONS for s in SENSE_NAMES] \
        + [f"healthy {s}" for s in SENSE_NAMES]
    lines = [_row(*head), _row(*["---"] * len(head))]
    for i, v in enumerate(sweep.display_values):
        cells = [f"{v:g}"] + [f"{sweep.sr[(loc, s)][i]:.4g}" for loc in LOCATIONS
                              for s in SENSE_NAMES] \
            + [f"{sweep.healthy[s][i]:.4g}" for s in SENSE_NAMES]
        lines.append(_row(*cells))
    return lines


def _contact_text(params: Any) -> str:
    """How the contacts of a reproduction's model are modelled, in one sentence."""
    if params.lubricant_viscosity is None and params.contact_damping == 0.0 \
            and params.waviness == 0.0:
        return ("the paper's contact: dry, undamped Hertz contacts and smooth races "
                "(`ModelParameters.paper()`)")
    return (f"the default model's realistic contact: an EHL film in series with Hertz "
            f"(oil {params.lubricant_viscosity} Pa s), Hunt-Crossley contact damping "
            f"({params.contact_damping:g} s/m) and raceway waviness "
            f"({params.waviness * 1e9:g} nm), see `docs/model.md`")


def _is_realistic(params: Any) -> bool:
    return "realistic" in _contact_text(params)


def render_comparison(paper: ReproductionResult, realistic: ReproductionResult) -> str:
    """Return the report section comparing the paper's contact with the realistic one.

    Both results must come from the same grids and speeds (``paper`` with
    :func:`contact_params` ``('paper')``, ``realistic`` with ``('realistic')``).
    """
    out = ["## 7. With the default model's realistic contact", "",
           f"The same cases and sweeps with {_contact_text(realistic.config.params)}; still "
           "measured like the paper (outer-race acceleration, no slip, no transfer path, no "
           "noise). Run time "
           f"{realistic.run_time:.1f} s for {realistic.n_simulations} simulations.", "",
           _row("#", "claim", "paper's contact", "realistic contact", "what changes"),
           _row(*["---"] * 5)]
    for i, (a, b) in enumerate(zip(paper.claims, realistic.claims, strict=True), start=1):
        change = "verdict unchanged" if a.verdict == b.verdict else \
            f"**{a.verdict} -> {b.verdict}**"
        out.append(_row(i, a.claim, f"**{a.verdict}**: {a.model}",
                        f"**{b.verdict}**: {b.model}", f"{change}; {b.where}"))
    out += ["", "Table 2, simulated column with the realistic contact: "
            + "; ".join(f"{SENSE_NAMES[r.sense]} {SYMBOL[r.location]} {r.simulated:.3f} Hz "
                        f"({r.simulated_error * 100:+.3f} %)" for r in realistic.table2)
            + ".", ""]
    for sweep in (realistic.width_sweep, realistic.load_sweep):
        what = "Fig. 12 analogue, SR against width" if sweep.variable == "width" else \
            "Fig. 13 analogue, SR against load"
        out += [f"{what} [m/s^2], realistic contact:", ""] + _sweep_table(sweep) + [""]
    return "\n".join(out)


def render_report(result: ReproductionResult, *, figures: bool = True,
                  compare: ReproductionResult | None = None) -> str:
    """Return the Markdown report of a reproduction.

    Parameters
    ----------
    result : ReproductionResult
    figures : bool, optional
        Whether to link the PNG figures that :func:`write_report` writes beside it.
    compare : ReproductionResult or None, optional
        The same reproduction with the realistic contact: adds a section that sets
        its claims beside ``result``'s (see :func:`render_comparison`).
    """
    cfg = result.config
    b = cfg.bearing
    mode = "quick (--quick)" if cfg.quick_mode else "full"
    contact = " --contact both" if compare is not None else (
        " --contact realistic" if _is_realistic(cfg.params) else "")
    cmd = "cmtool reproduce -o DIR" + (" --quick" if cfg.quick_mode else "") + contact
    out = [
        "# Reproduction of the seed paper with cmtool",
        "",
        "Tian et al., *Dynamic modeling and simulation of inter-shaft bearings with localized "
        "defects excited by time-varying displacement* "
        "(the seed paper): Table 2, Figs. 9-13 and "
        "the conclusions of sections 3-5, recomputed with `cmtool.model.simulate`.",
        "",
        f"- cmtool {result.version}, Python {platform.python_version()}, numpy "
        f"{np.__version__}",
        f"- started {result.started}; run time {result.run_time:.1f} s for "
        f"{result.n_simulations} simulations on {result.workers} worker process(es)",
        f"- mode: {mode}; regenerate with `{cmd}`",
        "",
        "## 1. Model and parameters",
        "",
        "In the model **slip, the casing transfer path and sensor noise are switched off**, "
        f"as in the paper's model; the contacts are {_contact_text(cfg.params)}. The "
        "corrections of "
        "the printed equations (sign of the contact deformation, load reacted by a "
        "supported outer race, contact stiffness units, clearance per roller, defect "
        "shape) are those of `docs/model.md`.",
        "",
        f"Bearing {b.designation} (Table 1): {b.n_elements} rollers, d = "
        f"{_mm(b.element_diameter)}, D_m = {_mm(b.pitch_diameter)}, contact angle "
        f"{b.contact_angle:g} deg, C_r = {b.radial_clearance * 1e6:g} um, masses "
        f"{cfg.params.inner_race_mass:g} / {cfg.params.outer_race_mass:g} kg, damping "
        f"{cfg.params.damping:g} N s/m. Speeds: inner race {cfg.inner_rpm:g} rpm, outer race "
        f"+-{cfg.outer_rpm:g} rpm (+ co-, - counter-rotation). Loads: "
        f"{cfg.validation_load:g} N (Figs. 9-11), {cfg.sweep_load:g} N (Fig. 12).",
        "",
        "### Values the paper leaves open",
        "",
        _row("parameter", "value used", "note"),
        _row("---", "---", "---"),
    ]
    out += [_row(*r) for r in _open_parameters(result)]
    out += ["", "### All model parameters (`ModelParameters`)", "",
            _row("name", "value", "unit"), _row("---", "---", "---")]
    units = cfg.params.units()
    out += [_row(k, v, units[k]) for k, v in cfg.params.to_dict().items()]
    out += [
        "",
        TABLE2_HEADING,
        "",
        "Kinematics: `cmtool.fault_frequencies`; simulated: the envelope-spectrum peak near "
        "the kinematic line (section 3 of this report); paper: Table 2 as printed. An "
        "erratum is marked where the printed value differs from the kinematics by more than "
        "0.5 %.",
        "",
        _row("rotation", "defect", "kinematics [Hz]", "simulated [Hz]", "simulated error",
             "paper, printed [Hz]", "erratum"),
        _row(*["---"] * 7),
    ]
    for r in result.table2:
        out.append(_row(SENSE_NAMES[r.sense], f"{LOCATION_NAMES[r.location]} "
                        f"({SYMBOL[r.location]})", f"{r.kinematic:.3f}", f"{r.simulated:.3f}",
                        f"{r.simulated_error * 100:+.3f} %", f"{r.paper:g}",
                        f"**{r.erratum}**" if r.erratum else "-"))
    out += ["", "The paper's own model gave 47.76 Hz and its experiment 47.21 Hz for the "
            "co-rotation BPFI (section 3.3), which confirms 47.17 Hz as a misprint.", "",
            "## 3. Figs. 9-11 analogues: time signals and envelope spectra", "",
            f"{cfg.validation_load:g} N, {_mm(cfg.validation_width)} defect, "
            f"{cfg.validation_duration:g} s simulated.", "",
            _row("case", "kinematic [Hz]", "peak [Hz]", "error",
                 f"harmonics 1-{cfg.n_harmonics} [m/s^2]", "lowest SNR",
                 "largest line [Hz]", "SR [m/s^2]"),
            _row(*["---"] * 8)]
    for c in result.cases:
        out.append(_row(c.label, f"{c.f_kinematic:.3f}", f"{c.peak_freq:.3f}",
                        f"{c.error * 100:+.3f} %",
                        ", ".join(f"{a:.3g}" for a in c.harmonic_amplitudes),
                        f"{c.harmonic_snr.min():.0f}", f"{c.largest_freq:.2f}",
                        f"{c.sr:.4g}"))
    out.append("")
    if figures:
        for c in result.cases:
            name, caption = FIGURES[(c.location, c.sense)]
            out += [f"![{caption}]({name})", "", f"*{caption}.*", ""]
    out += ["## 4. Figs. 12-13 analogues: SR amplitude", "",
            f"Fig. 12: widths {', '.join(f'{v:g}' for v in result.width_sweep.display_values)}"
            f" mm at {cfg.sweep_load:g} N. Fig. 13: loads "
            f"{', '.join(f'{v:g}' for v in result.load_sweep.display_values)} N at "
            f"{_mm(cfg.sweep_width)}. {cfg.sweep_duration:g} s per point. 'healthy' is the "
            "same bearing without a defect at the same condition.", ""]
    for key, sweep in (("width", result.width_sweep), ("load", result.load_sweep)):
        name, caption = FIGURES[key]
        if figures:
            out += [f"![{caption}]({name})", "", f"*{caption}.*", ""]
        out += [f"SR [m/s^2], {caption.split(': ')[1]}:", ""] + _sweep_table(sweep) + [""]
    out += ["## 5. Claims of the paper against the model", "",
            "What the model gives, with fixed rules (below); no parameter was tuned to make a "
            "claim hold.", "",
            _row("#", "claim (paper section)", "what the model gives", "verdict",
                 "where it holds, where not", "why"),
            _row(*["---"] * 6)]
    for i, cl in enumerate(result.claims, start=1):
        out.append(_row(i, f"{cl.claim} ({cl.source})", cl.model, f"**{cl.verdict}**",
                        cl.where, cl.why))
    out += ["", "Rules of the verdicts: a growth claim *holds* for a curve when every step of "
            "the grid increases SR, *partly* when the Spearman rank correlation is at least "
            "0.5 but some steps decrease, else it *does not hold*; over several curves it "
            "holds if it holds for all, does not hold if it fails for all, else partly. A "
            "comparison (A > B) holds if true at every grid point of both sweeps, partly if "
            "at least half. Harmonics: each of the first "
            f"{cfg.n_harmonics} harmonics with SNR > 3 over the local floor and strictly "
            "decreasing. Frequencies: error below 1 %.", "",
            "## 6. Regenerate", "",
            f"`{cmd}` (add `-q` for no progress bar). The run is deterministic: every "
            "simulation's seed is derived from the root seed "
            f"{cfg.seed} and its index (with slip and noise off it only draws the raceway "
            "profiles of the realistic contact).", ""]
    if compare is not None:
        out += [render_comparison(result, compare)]
    return "\n".join(out)


def write_report(result: ReproductionResult, out_dir: str | os.PathLike[str], *,
                 figures: bool = True, compare: ReproductionResult | None = None,
                 overwrite: bool = True) -> Path:
    """Write ``report.md`` (and the PNG figures) of a reproduction into ``out_dir``.

    Parameters
    ----------
    result : ReproductionResult
    out_dir : path-like
        Folder, created if missing.
    figures : bool, optional
        Whether to draw the figures of ``result`` (default True).
    compare : ReproductionResult or None, optional
        The same reproduction with the realistic contact (see :func:`render_report`).
    overwrite : bool, optional
        Whether existing files of the same names are replaced (default True). If
        False, such a file (one made while the figures are drawn, too) is kept and
        :class:`~cmtool.InvalidParameterError` is raised.

    Returns
    -------
    pathlib.Path
        The path of ``report.md``.
    """
    if not isinstance(result, ReproductionResult):
        raise TypeError(f"result must be a ReproductionResult, got {type(result).__name__}")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InvalidParameterError(f"Invalid value for the 'out_dir' parameter. Allowed "
                                    f"values are folders, but got the file {str(out)!r} "
                                    "instead.")
    out.mkdir(parents=True, exist_ok=True)
    if figures:
        from ..plotting import save_case_figure, save_sweep_figure

        for c in result.cases:
            name, caption = FIGURES[(c.location, c.sense)]
            save_case_figure(c, out / name, title=f"{caption} ({c.load:g} N, "
                                                  f"{c.width * 1e3:g} mm defect)",
                             overwrite=overwrite)
        for key, sweep in (("width", result.width_sweep), ("load", result.load_sweep)):
            name, caption = FIGURES[key]
            save_sweep_figure(sweep, out / name, title=caption, overwrite=overwrite)
    report = out / "report.md"
    write_text_atomic(report, render_report(result, figures=figures, compare=compare),
                      overwrite=overwrite)
    logger.info("reproduce: wrote %s", report)
    return report
