"""The README's claims: its annotated case is valid and runs, its set-up commands are what CI
runs, and its verification table is what `sdsm verify` computes."""
import re
from pathlib import Path

import numpy as np

import sdsm
from sdsm.reference.verification import rows, table

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _block(heading: str, lang: str) -> str:
    section = README[README.index(heading):]
    return re.search(rf"```{lang}\n(.*?)```", section, re.S).group(1)


def test_annotated_case_validates_and_runs():
    doc = sdsm.case_from_text(_block("## A case file, annotated", "yaml"), base_dir=ROOT)
    doc = sdsm.case_from_text(doc.text, overrides=["solver.end_time=3.0"])
    result = sdsm.run(sdsm.build(doc))
    assert np.abs(result.bodies()["car"]["lateral"]["displacement"]).max() > 0


def test_ci_runs_the_readme_test_command():
    commands = _block("## Set-up on a fresh machine", "sh").splitlines()
    test_command = commands[1].split("#")[0].strip()
    assert test_command == "python3 -m pytest -q"
    assert (ROOT / ".ci" / "run").read_text().strip().splitlines()[-1] == test_command


def test_verification_table_is_current_and_within_tolerance():
    for name, exact, got in rows(10):
        assert abs(got - exact) <= 1e-6 * abs(exact), name
    for line in table(10, markdown=True).splitlines()[2:]:
        # quantity, exact and sdsm columns as printed (the error column may differ in the
        # last digit between machines)
        assert line.rsplit("|", 2)[0] in README, line
