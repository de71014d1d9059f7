"""The rendered report as a person meets it: headless Chromium loads it in a 1280×800 window, every
figure renders, nothing is fetched from the network, nothing goes wrong in the console, and the
answer box is on the first screen (issue 16)."""

import html
import json
import re
import shutil
import subprocess

import pytest

from fixtures.reports import KINDS

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

# Put first into a copy of the page's <head>: every console error and failed load, from the start.
CATCH = """<script>
window.probeErrors = [];
const realError = console.error;
console.error = (...args) => { window.probeErrors.push(args.map(String).join(' ')); realError.apply(console, args); };
window.addEventListener('error', e => window.probeErrors.push(String(e.message || (e.target && (e.target.src ||
  e.target.href)) || e)), true);
</script>"""
# Appended to it: once loaded (and a moment later, for what loads late), what a reader would see go wrong.
PROBE = """<script>
window.addEventListener('load', () => setTimeout(() => {
  const imgs = Array.from(document.images);
  const broken = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt || i.src.slice(0, 80));
  const fetched = performance.getEntriesByType('resource').map(e => e.name);
  const box = document.getElementById('answer');
  document.body.setAttribute('data-probe', JSON.stringify({images: imgs.length, broken: broken,
    title: document.title, hostile: window.hostile === 1, errors: window.probeErrors,
    remote: fetched.filter(name => !/^(file|data|blob|about):/.test(name)),
    answer_bottom: box ? box.getBoundingClientRect().bottom : null, scrolled: window.scrollY,
    scroll_width: document.documentElement.scrollWidth, client_width: document.documentElement.clientWidth,
    statuses: Array.from(document.querySelectorAll('[data-session]')).map(a => ({session: a.dataset.session,
      status: a.querySelector('[data-status]').dataset.status, bottom: a.getBoundingClientRect().bottom,
      right: a.getBoundingClientRect().right})),
    rig: Array.from(document.querySelectorAll('#answer figure.spotcal-rig img')).map(i => ({loaded:
      i.complete && i.naturalWidth > 0, bottom: i.getBoundingClientRect().bottom, width: i.width}))}));
}, 500));
</script>"""
# A remote script, stylesheet, image or CSS import written into the page itself.
REMOTE = re.compile(r"""(?:\b(?:src|href)\s*=\s*["']?|url\(\s*["']?|@import\s+["']?)(?:https?:)?//""", re.I)
WINDOW = (1280, 800)

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Chromium not installed (apt-get install chromium)")


def probe(page, tmp_path):
    """Load ``page`` (next to its relative links) in headless Chromium; return the probe's findings."""
    copy = page.with_name(page.stem + ".probe.html")
    text = page.read_text(encoding="utf-8")
    copy.write_text(text.replace("<head>", "<head>" + CATCH, 1).replace("</body>", PROBE + "</body>"), encoding="utf-8")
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
        f"--window-size={WINDOW[0]},{WINDOW[1]}",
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
    assert seen["title"] == "spotcal lab report mini" and seen["images"] == 5 and seen["broken"] == [], seen
    assert not seen["hostile"], "text from the inputs ran as a script"


@pytest.mark.parametrize("name", [*KINDS, "index"])
def test_every_page_opens_offline_without_console_errors(rendered, tmp_path, name):  # noqa: F811
    page = rendered / ("index.html" if name == "index" else f"{name}/report.html")
    assert not REMOTE.findall(page.read_text(encoding="utf-8")), "the page names a remote resource"
    seen = probe(page, tmp_path)
    assert seen["remote"] == [] and seen["errors"] == [] and seen["broken"] == [], seen
    assert not seen["hostile"], "text from the inputs ran as a script"


@pytest.mark.parametrize("name", [name for name, kind in KINDS.items() if kind != "static"])
def test_the_answer_box_is_on_the_first_screen(rendered, tmp_path, name):  # noqa: F811
    seen = probe(rendered / name / "report.html", tmp_path)
    assert seen["scrolled"] == 0 and seen["answer_bottom"] is not None, seen
    assert seen["answer_bottom"] <= WINDOW[1], seen


def test_the_probe_sees_a_remote_request_and_a_console_error(tmp_path):
    page = tmp_path / "remote.html"
    page.write_text(
        '<html><head><script src="https://cdn.example.invalid/require.js"></script></head>'
        '<body><script>console.error("boom")</script></body></html>'
    )
    assert REMOTE.findall(page.read_text())
    seen = probe(page, tmp_path)
    assert seen["remote"] == ["https://cdn.example.invalid/require.js"] and "boom" in seen["errors"], seen


def test_index_loads_and_its_headline_figure_renders(rendered, tmp_path):  # noqa: F811
    seen = probe(rendered / "index.html", tmp_path)
    assert seen["title"] == "spotcal results" and seen["images"] == 1 and seen["broken"] == [], seen


@pytest.mark.parametrize("name", [name for name, kind in KINDS.items() if kind != "static"])
def test_every_calibration_report_shows_the_rig_on_its_first_screen(rendered, tmp_path, name):  # noqa: F811
    """Issue 28 items 5-6: the rig's picture in the answer box, loaded, readable and in view."""
    seen = probe(rendered / name / "report.html", tmp_path)
    assert len(seen["rig"]) == 1 and seen["rig"][0]["loaded"], seen
    assert seen["rig"][0]["bottom"] <= WINDOW[1] and seen["rig"][0]["width"] >= 400, seen


def test_the_index_of_ten_sessions_fits_1280_px_with_every_status_in_view(rendered, tmp_path):  # noqa: F811
    """Issue 28 item 6: no horizontal scroll at 1280 px, and each of ten sessions' status on the first screen."""
    from spotcal.report.stage import index

    raw = rendered.parent / "raw"
    names = list(KINDS)
    for k in range(10 - len(names)):  # more board sessions, each a copy of the first
        copy = f"board_copy_{k}"
        if not (rendered / copy).exists():
            shutil.copytree(rendered / "board", rendered / copy)
            shutil.copytree(raw / "board", raw / copy)
        names.append(copy)
    page = tmp_path / "index.html"
    index(page, names, rendered, raw)
    shutil.copy(page, rendered / "index_ten.html")  # beside the sessions: its links and pictures resolve
    seen = probe(rendered / "index_ten.html", tmp_path)
    assert seen["broken"] == [] and seen["errors"] == [], seen
    assert seen["scroll_width"] <= seen["client_width"] <= WINDOW[0], seen
    assert sorted(s["session"] for s in seen["statuses"]) == sorted(names), seen
    assert {s["status"] for s in seen["statuses"]} >= {"ok", "warned"}, seen
    assert all(s["bottom"] <= WINDOW[1] and s["right"] <= WINDOW[0] for s in seen["statuses"]), seen
