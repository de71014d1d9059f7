"""envs/*.yaml (for `snakemake --sdm conda`) carry exactly the pins of requirements.lock, and every
rule names one that exists."""

import re
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
LOCK = {
    name.lower(): line
    for line in (ROOT / "requirements.lock").read_text().splitlines()
    if "==" in line
    for name in [line.split("==")[0].strip()]
}
ENVS = sorted((ROOT / "envs").glob("*.yaml"))


def pip_pins(env: Path) -> list[str]:
    deps = yaml.safe_load(env.read_text())["dependencies"]
    return [pin for dep in deps if isinstance(dep, dict) for pin in dep.get("pip", [])]


@pytest.mark.parametrize("env", ENVS, ids=[e.stem for e in ENVS])
def test_env_pins_are_the_lock_file_pins(env):
    pins = pip_pins(env)
    assert pins, f"{env.name} installs nothing with pip"
    for pin in pins:
        name = pin.split("==")[0].strip().lower()
        assert LOCK.get(name) == pin, f"{env.name}: {pin} but requirements.lock has {LOCK.get(name)}"


def test_every_rule_names_an_existing_env():
    for smk in sorted((ROOT / "workflow" / "rules").glob("*.smk")):
        text = smk.read_text()
        rules = re.findall(r"^rule (\w+):", text, re.M)
        envs = re.findall(r"^\s+conda:\s*\n\s+\"([^\"]+)\"", text, re.M)
        assert len(envs) == len(rules), f"{smk.name}: {len(rules)} rules but {len(envs)} conda: directives"
        for env in envs:
            assert (smk.parent / env).resolve().is_file(), f"{smk.name}: {env} does not exist"
