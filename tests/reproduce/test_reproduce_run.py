"""``cmtool reproduce --quick`` end to end: the report's Table 2 against the kinematics.

The quick run (54 short simulations on 2 worker processes) takes about 10 s.
"""

from __future__ import annotations

import os
import re

import matplotlib.image
import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool import InvalidParameterError, OperatingCondition, example_bearing, fault_frequencies
from cmtool.cli import main
from cmtool.reproduce import PAPER_TABLE2, ReproduceConfig, run_reproduction
from cmtool.reproduce._report import FIGURES, TABLE2_HEADING

SENSE = {"co-rotation": "co", "counter-rotation": "counter"}
LOCATION = {"inner race (BPFI)": "inner_race", "outer race (BPFO)": "outer_race"}


def table_after(text: str, heading: str) -> list[list[str]]:
    """The first Markdown table after ``heading``, without its header rows."""
    lines = text.splitlines()
    start = lines.index(heading)
    rows = []
    for line in lines[start + 1:]:
        if line.startswith("|"):
            rows.append([c.strip() for c in line.strip("|").split("|")])
        elif rows:
            break
    return rows[2:]


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    # its run time is measured by bench/bench_reproduce.py, not here
    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--quick", "-q", "-o", str(out)]) == 0
    return out, (out / "report.md").read_text()


def test_the_parameter_table_gives_every_model_parameter_its_unit(quick_report):
    # the table printed values without units (inner_race_mass 0.3, damping 200.0)
    from cmtool.model import ModelParameters

    _, text = quick_report
    rows = table_after(text, "### All model parameters (`ModelParameters`)")
    units = ModelParameters.units()
    assert [r[0] for r in rows] == list(units)
    assert all(len(r) == 3 and r[2] == units[r[0]] for r in rows)
    assert {r[0]: r[2] for r in rows}["damping"] == "N s/m"


def test_table2_kinematics_column_is_the_kinematics(quick_report):
    _, text = quick_report
    rows = table_after(text, TABLE2_HEADING)
    assert len(rows) == 4
    bearing = example_bearing()
    for row in rows:
        sense, location = SENSE[row[0]], LOCATION[row[1]]
        outer = 625.0 if sense == "co" else -625.0
        ff = fault_frequencies(bearing, OperatingCondition.from_rpm(1000, outer,
                                                                    radial_load=200))
        expected = ff.bpfi if location == "inner_race" else ff.bpfo
        # printed with 3 decimals
        assert_allclose(float(row[2]), expected, rtol=0, atol=6e-4)


def test_table2_hand_values(quick_report):
    # model-notes: co 47.702 / 33.548 Hz, counter 206.707 / 145.376 Hz
    _, text = quick_report
    kin = {(SENSE[r[0]], LOCATION[r[1]]): float(r[2])
           for r in table_after(text, TABLE2_HEADING)}
    assert kin == {("co", "inner_race"): 47.702, ("co", "outer_race"): 33.548,
                   ("counter", "inner_race"): 206.707, ("counter", "outer_race"): 145.376}


def test_table2_simulated_peaks_match_the_kinematics(quick_report):
    _, text = quick_report
    df = 1.0 / (ReproduceConfig.quick().validation_duration - ReproduceConfig.quick().settle)
    for row in table_after(text, TABLE2_HEADING):
        kin, sim = float(row[2]), float(row[3])
        # within one bin of the envelope spectrum, and the paper's 1 % claim
        assert abs(sim - kin) <= df
        assert abs(sim - kin) / kin < 0.01
        # the printed error column agrees with the two frequencies, both printed with
        # 3 decimals (+-5e-4 Hz each) and the error with 3 decimals of a percent
        err = float(row[4].rstrip(" %")) / 100
        assert_allclose(err, (sim - kin) / kin, rtol=0, atol=1e-3 / kin + 5e-6)


def test_table2_paper_column_and_errata(quick_report):
    _, text = quick_report
    rows = table_after(text, TABLE2_HEADING)
    marked = {}
    for row in rows:
        key = (SENSE[row[0]], LOCATION[row[1]])
        assert float(row[5]) == PAPER_TABLE2[key]
        marked[key] = row[6]
    assert marked[("co", "outer_race")] == "-"
    assert "misprint" in marked[("co", "inner_race")]
    assert "47.70" in marked[("co", "inner_race")]
    assert "swapped" in marked[("counter", "inner_race")]
    assert "swapped" in marked[("counter", "outer_race")]


def test_figures_are_written_and_open(quick_report):
    out, text = quick_report
    for name, _caption in FIGURES.values():
        img = matplotlib.image.imread(out / name)
        assert img.shape[0] > 300 and img.shape[1] > 600
        assert np.ptp(img[..., :3]) > 0.5  # not a blank canvas
        assert f"]({name})" in text


def test_claims_table_has_every_claim_with_a_verdict(quick_report):
    _, text = quick_report
    rows = table_after(text, "## 5. Claims of the paper against the model")
    assert len(rows) == 7
    for row in rows:
        assert row[3].strip("*") in ("holds", "partly", "does not hold")
        assert row[5]  # a reason is given
    claims = " ".join(r[1] for r in rows)
    for words in ("defect size", "radial load", "counter-rotation than in co-rotation",
                  "inner-race defect than for an outer-race", "harmonics"):
        assert words in claims


def test_report_states_open_parameters_version_and_run_time(quick_report):
    _, text = quick_report
    for words in ("roller length", "support stiffness", "defect depth", "simulated duration",
                  "output sample rate", "slip, the casing transfer path and sensor noise are "
                  "switched off", "cmtool 0.", "run time", "--quick"):
        assert words in text
    assert re.search(r"run time \d+\.\d s for \d+ simulations on 2 worker", text)


def test_report_cites_nothing_outside_the_repository(quick_report):
    # a user's report named the seed paper's folder beside a development checkout
    _, text = quick_report
    assert "../" not in text and "model-notes" not in text
    assert "docs/model.md, deviation 3" in text


def test_workers_do_not_change_the_result():
    cfg = ReproduceConfig.quick(widths=(0.5e-3, 1.0e-3), loads=(200.0, 400.0),
                                validation_duration=0.3, sweep_duration=0.2)
    one = run_reproduction(cfg, workers=1)
    two = run_reproduction(cfg, workers=2)
    for key, values in one.width_sweep.sr.items():
        assert_allclose(two.width_sweep.sr[key], values, rtol=1e-12, atol=0)
    assert [r.simulated for r in one.table2] == [r.simulated for r in two.table2]


def test_cli_rejects_bad_workers(capsys, tmp_path):
    assert main(["reproduce", "--quick", "--workers", "0", "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "'workers'" in err and len(err.strip().splitlines()) == 1


def test_workers_are_at_most_one_per_simulation(monkeypatch):
    import cmtool.reproduce._run as run

    class Stop(Exception):
        pass

    def stand_in(config, tasks, *, workers, progress):
        raise Stop(len(tasks), workers)  # the pool size the run asks for

    monkeypatch.setattr(run, "run_tasks", stand_in)
    cfg = ReproduceConfig.quick(widths=(0.5e-3, 1.0e-3), loads=(200.0, 400.0),
                                validation_duration=0.3, sweep_duration=0.2)
    with pytest.raises(Stop) as stop:
        run_reproduction(cfg, workers=1000)
    n_tasks, workers = stop.value.args
    assert 1 <= workers <= min(n_tasks, 2 * (os.cpu_count() or 1))


def test_cli_refuses_an_empty_output_folder(capsys, tmp_path, monkeypatch):
    # '' is the working folder: report.md and the figures landed there
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "--quick", "--no-figures", "-o", ""]) == 2
    assert "The output folder is ''" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_cli_rejects_a_file_as_output(capsys, tmp_path):
    target = tmp_path / "file.txt"
    target.write_text("x")
    cfg_args = ["reproduce", "--quick", "--no-figures", "-q", "-o", str(target)]
    assert main(cfg_args) == 2
    assert "'-o/--output'" in capsys.readouterr().err


def test_write_report_rejects_a_file(tmp_path):
    from cmtool.reproduce import write_report

    target = tmp_path / "file.txt"
    target.write_text("x")
    cfg = ReproduceConfig.quick(widths=(0.5e-3, 1.0e-3), loads=(200.0, 400.0),
                                validation_duration=1.0, sweep_duration=0.2)
    result = run_reproduction(cfg, workers=1)
    with pytest.raises(InvalidParameterError, match="'out_dir'"):
        write_report(result, target)


def test_a_progress_that_is_not_callable_is_refused_at_the_entry():
    with pytest.raises(TypeError, match=r"progress must be a callable .* or None, got str"):
        run_reproduction(ReproduceConfig.quick(), workers=1, progress="bar")


@pytest.mark.slow
def test_full_run_table2_and_sweep(tmp_path):
    assert main(["reproduce", "-q", "-o", str(tmp_path)]) == 0
    text = (tmp_path / "report.md").read_text()
    for row in table_after(text, TABLE2_HEADING):
        assert abs(float(row[3]) - float(row[2])) / float(row[2]) < 0.001
    assert len(table_after(text, "SR [m/s^2], SR amplitude against defect width:")) == 20


def test_the_realistic_contact_sets_its_claims_beside_the_papers():
    # Two small reproductions, the paper's contact and the default model's realistic one:
    # the comparison section lists every claim with both verdicts and what changed.
    from cmtool.reproduce import contact_params, render_report

    cfg = ReproduceConfig.quick(widths=(0.5e-3, 1e-3), loads=(200.0, 400.0),
                                validation_duration=1.0, sweep_duration=0.2)
    paper = run_reproduction(cfg, workers=1)
    realistic = run_reproduction(cfg.replace(params=contact_params("realistic")), workers=1)
    assert realistic.config.params.waviness > 0.0 and not realistic.config.params.slip
    text = render_report(paper, figures=False, compare=realistic)
    assert "the paper's contact: dry, undamped Hertz contacts" in text
    rows = table_after(text, "## 7. With the default model's realistic contact")
    assert len(rows) == len(paper.claims) == len(realistic.claims)
    for row, a, b in zip(rows, paper.claims, realistic.claims, strict=True):
        assert row[2].startswith(f"**{a.verdict}**") and row[3].startswith(f"**{b.verdict}**")
        changed = f"**{a.verdict} -> {b.verdict}**"
        assert row[4].startswith("verdict unchanged" if a.verdict == b.verdict else changed)
    # the realistic run is a different model: its SR values differ from the paper's
    assert not np.allclose(paper.width_sweep.sr[("outer_race", "co")],
                           realistic.width_sweep.sr[("outer_race", "co")])


def test_cli_contact_choice_is_checked(capsys, tmp_path):
    from cli_helpers import assert_one_line_error, run

    code, _, err = run(capsys, "reproduce", "--quick", "--contact", "dry", "-o",
                       str(tmp_path / "r"))
    assert_one_line_error(code, err, "--contact")
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("widths", [(0.5e-3,), (1e-3, 0.5e-3), (0.5e-3, 10**400)])
def test_widths_that_are_no_increasing_grid_are_refused_by_name(widths):
    # an integer past float gave a bare OverflowError
    with pytest.raises(InvalidParameterError, match="'widths'"):
        ReproduceConfig.quick(widths=widths)


@pytest.mark.parametrize("name", ["report.md", "fig13_sr_vs_load.png"])
def test_cli_keeps_an_output_made_during_the_run(capsys, tmp_path, monkeypatch, name):
    # the names were checked before the simulations, then written with replacing: a
    # file put there meanwhile (another run's) was lost without --overwrite
    import cmtool.reproduce as reproduce

    real = reproduce.run_reproduction

    def stand_in(config, **kwargs):
        (tmp_path / name).write_text("theirs")
        return real(config.replace(widths=(0.5e-3, 1.0e-3), loads=(200.0, 400.0),
                                   validation_duration=1.0, sweep_duration=0.2), **kwargs)

    monkeypatch.setattr(reproduce, "run_reproduction", stand_in)
    args = ["reproduce", "--quick", "-q", "--workers", "1", "-o", str(tmp_path)]
    assert main(args + (["--no-figures"] if name == "report.md" else [])) == 2
    err = capsys.readouterr().err
    assert "exists; refusing to overwrite" in err and len(err.strip().splitlines()) == 1
    assert (tmp_path / name).read_text() == "theirs"
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]
    assert main(args + ["--overwrite"]) == 0  # --overwrite still replaces it
    assert (tmp_path / name).read_bytes() != b"theirs"
