"""spotcal.paths names a session's files as the workflow's rules do: every keyword and file name of
`RULES` is one the rule itself declares (a rule renamed or a file renamed on one side fails here)."""

import re
from pathlib import Path

import pytest

from spotcal.paths import RULES, rule_files

ROOT = Path(__file__).resolve().parents[2]
SMK = "\n".join(p.read_text() for p in sorted((ROOT / "workflow" / "rules").glob("*.smk")))


def rule_text(name: str) -> str:
    match = re.search(rf"^rule {name}:\n(.*?)(?=^\S|\Z)", SMK, re.M | re.S)
    assert match, f"no rule {name} in workflow/rules"
    return match.group(1)


@pytest.mark.parametrize("rule", sorted(RULES))
def test_every_keyword_is_a_declared_input_or_output_with_that_file(rule):
    text = rule_text(rule)
    for keyword, (root, name) in RULES[rule].items():
        if keyword == "session_yaml":  # from unpack(session_inputs) in rules/common.smk
            assert "unpack(session_inputs)" in text and '"session_yaml": raw(' in SMK
            continue
        function = "res" if root == "results" else "raw"
        declared = re.search(rf"\b{keyword}=(?:report\()?\s*{function}\(\"{{session}}\", \"{re.escape(name)}\"\)", text)
        assert declared, f"rule {rule} does not declare {keyword}={function}(..., {name!r})"


def test_rule_files_puts_raw_and_results_files_in_their_folders(tmp_path):
    files = rule_files("calibrate", tmp_path / "raw" / "s", tmp_path / "results" / "s")
    assert files["session_yaml"] == tmp_path / "raw" / "s" / "session.yaml"
    assert files["calibration"] == tmp_path / "results" / "s" / "calibration.json"
