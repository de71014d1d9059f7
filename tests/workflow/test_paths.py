"""spotcal.paths names a session's files as the workflow's rules do: every keyword and file name of
`RULES` is one the rule itself declares (a rule renamed or a file renamed on one side fails here)."""

import re
from pathlib import Path

import pytest

from spotcal.paths import RULES, rule_files

ROOT = Path(__file__).resolve().parents[2]
SMK = "\n".join(p.read_text() for p in sorted((ROOT / "workflow" / "rules").glob("*.smk")))


# stage calls a calibration rule's job makes after its calibration (spotcal.jobs): a rule that declares
# their files, and its keyword for the call's figures
PARTS = {"thesis_calibration": ("calibrate_thesis", "thesis_figures"), "plan_poses": ("calibrate_plan", "plan_figures")}


def rule_text(name: str) -> str:
    match = re.search(rf"^rule {name}:\n(.*?)(?=^\S|\Z)", SMK, re.M | re.S)
    assert match, f"no rule {name} in workflow/rules"
    return match.group(1)


def declarations(name: str) -> str:
    """A rule's text with the dicts it unpacks (``**CALIBRATION``) and the input functions it unpacks
    (``unpack(calibration_inputs)``) written out."""
    text, tables = rule_text(name), []
    while found := [t for t in re.findall(r"\*\*([A-Z_]+),", text) if t not in tables]:  # dicts of dicts too
        tables += found
        text += "".join(re.search(rf"^{t} = dict\(\n(.*?)^\)", SMK, re.M | re.S).group(1) for t in found)
    for function in re.findall(r"unpack\((\w+)\)", text):
        text += re.search(rf"^def {function}\(.*?(?=^\S)", SMK, re.M | re.S).group(0)
    return text


@pytest.mark.parametrize("rule", sorted(RULES))
def test_every_keyword_is_a_declared_input_or_output_with_that_file(rule):
    declaring, figures = PARTS.get(rule, (rule, "figures"))
    text = declarations(declaring)
    for keyword, (root, name) in RULES[rule].items():
        if keyword == "session_yaml":  # from session_inputs in rules/common.smk
            assert re.search(r"unpack\(session_inputs\)|\*\*session_inputs\(wildcards\)", text)
            assert '"session_yaml": raw(' in SMK
            continue
        keyword = figures if keyword == "figures" else keyword
        function = "res" if root == "results" else "raw"
        declared = re.search(rf"\b{keyword}=(?:report\()?\s*{function}\(\"{{session}}\", \"{re.escape(name)}\"\)", text)
        returned = re.search(rf"\"{keyword}\": {function}\(wildcards.session, \"{re.escape(name)}\"\)", text)
        assert declared or returned, f"rule {declaring} does not declare {keyword}={function}(..., {name!r})"


def test_rule_files_puts_raw_and_results_files_in_their_folders(tmp_path):
    files = rule_files("calibrate", tmp_path / "raw" / "s", tmp_path / "results" / "s")
    assert files["session_yaml"] == tmp_path / "raw" / "s" / "session.yaml"
    assert files["calibration"] == tmp_path / "results" / "s" / "calibration.json"
