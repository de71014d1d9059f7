"""The rendered report as a person meets it: headless Chromium loads it and every figure renders."""

import html
import json
import re
import shutil
import subprocess

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

# Appended to a copy of the page: after load, record what a reader would see go wrong.
PROBE = """<script>
window.addEventListener('load', () => {
  const imgs = Array.from(document.images);
  const broken = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt || i.src.slice(0, 80));
  document.body.setAttribute('data-probe', JSON.stringify({images: imgs.length, broken: broken,
    title: document.title, hostile: window.hostile === 1}));
});
</script>"""

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Chromium not installed (apt-get install chromium)")


def probe(page, tmp_path):
    """Load ``page`` (next to its relative links) in headless Chromium; return the probe's findings."""
    copy = page.with_name(page.stem + ".probe.html")
    copy.write_text(page.read_text(encoding="utf-8").replace("</body>", PROBE + "</body>"), encoding="utf-8")
    command = [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--allow-file-access-from-files",
        f"--user-data-dir={tmp_path / 'chromium-profile'}",
        "--virtual-time-budget=10000",
        "--dump-dom",
        copy.as_uri(),
    ]
    dom = subprocess.run(command, capture_output=True, text=True, timeout=90).stdout
    found = re.search(r'data-probe="([^"]*)"', dom)
    assert found, f"the page did not finish loading in Chromium: {copy}"
    return json.loads(html.unescape(found.group(1)))


def test_session_report_loads_with_every_figure(rendered, tmp_path):  # noqa: F811
    seen = probe(rendered / "mini" / "report.html", tmp_path)
    assert seen["title"] == "spotcal lab report mini" and seen["images"] == 2 and seen["broken"] == [], seen
    assert not seen["hostile"], "text from the inputs ran as a script"


def test_index_loads_and_its_headline_figure_renders(rendered, tmp_path):  # noqa: F811
    seen = probe(rendered / "index.html", tmp_path)
    assert seen["title"] == "spotcal results" and seen["images"] == 1 and seen["broken"] == [], seen
