"""docs/first-session.md shows only commands that exist: every ``spotcal`` line in its shell blocks
parses with the sub-command's own arguments, and every ``--flag`` it uses is one of them."""

import re
import shlex
from pathlib import Path

import pytest

from spotcal.cli import parse

DOC = Path(__file__).resolve().parents[1] / "docs" / "first-session.md"


def commands() -> list[str]:
    blocks = re.findall(r"```bash\n(.*?)```", DOC.read_text(), re.S)
    lines = [re.sub(r"\s+#.*$", "", line) for block in blocks for line in block.splitlines()]
    return [line for line in lines if line.startswith("spotcal ")]


def test_the_walkthrough_shows_every_target_and_both_importers():
    shown = " ".join(commands())
    for needed in ("--type chessboard", "--type charuco", "--type circles", "spotcal import ", "spotcal import-bag"):
        assert needed in shown
    assert len(commands()) >= 15


@pytest.mark.parametrize("line", commands())
def test_every_command_shown_parses(line):
    args, module = parse(shlex.split(line)[1:])
    assert callable(module.run) and args.command == shlex.split(line)[1]
