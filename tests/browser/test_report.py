"""report.html in headless Chromium (Debian's package), every network request blocked.

For the reports of `paper`, `thruster-fault`, a 20-run `paper-mc` campaign, a
two-folder comparison, a run that ends early and a scenario whose text is
hostile markup, it checks: no console error and no uncaught exception; every
chart the page describes exists and has drawn (coloured pixels on its canvas:
uPlot's, or the 3-D and plane views' own); the metrics table holds the values
of metrics.json (summary.json for a campaign) to four significant digits; the
3-D view turns when dragged and zooms on the wheel, a plane view reads out
the point under the mouse; no script of the scenario ran. It prints each
page's draw time (navigation to every chart drawn) against the 2 s target,
and when its first frame was on screen.
Screenshots go to $AUVTRACK_BROWSER_OUT.
"""

import hashlib
import json
import math
import os
import pathlib
import re
import shutil
import subprocess

import pytest
from playwright.sync_api import sync_playwright

BIN = os.path.abspath(os.environ["AUVTRACK_BIN"])
OUT = pathlib.Path(os.environ["AUVTRACK_BROWSER_OUT"]).resolve()
CHROMIUM = os.environ.get("AUVTRACK_CHROMIUM", "/usr/bin/chromium")
# The draw time is a benchmark, not a test (this machine's speed drifts by
# 2x and CI shares it): it is printed against the 2 s target; the test fails
# only when a page takes so long that it is broken.
DRAW_TARGET_MS = 2000
DRAW_BROKEN_MS = 60000

HOSTILE_NAME = "<img src=x onerror=window.__xss=1>"
HOSTILE_KEY = "<img src=x onerror=window.__xss=6>"
HOSTILE_COLUMN = "</script><script>window.__xss=7</script>"
HOSTILE_DESCRIPTION = (
    "</script><script>window.__xss=2</script> <img src=x onerror=window.__xss=3> "
    "[click](javascript:window.__xss=4) <a href=\"javascript:window.__xss=5\">link</a>"
)


def auvtrack(*args, ok=(0, 1)):
    done = subprocess.run([BIN, *args], cwd=OUT, capture_output=True, text=True)
    assert done.returncode in ok, f"auvtrack {' '.join(args)}: exit {done.returncode}\n{done.stderr}"
    return done


def significant(x):
    """The report's four significant digits (auvtrack's table rule)."""
    if x is None or not math.isfinite(x):
        return "—"
    a = abs(x)
    if a == 0:
        return "0"
    if 1e-2 <= a < 1e5:
        rounded = float(f"{x:.3e}")
        digits = max(0, 3 - math.floor(math.log10(abs(rounded))))
        return f"{x:.{digits}f}"
    mantissa, exponent = f"{x:.3e}".split("e")
    return f"{mantissa}e{int(exponent)}"


@pytest.fixture(scope="session")
def folders():
    OUT.mkdir(parents=True, exist_ok=True)
    for name in ["paper", "thruster-fault", "paper-mc", "steep", "hostile"]:
        shutil.rmtree(OUT / name, ignore_errors=True)
    auvtrack("run", "paper", "--out", "paper", "--quiet")
    auvtrack("run", "thruster-fault", "--out", "thruster-fault", "--quiet")
    auvtrack("mc", "paper-mc", "--runs", "20", "--seed", "1", "--out", "paper-mc", "--quiet")
    auvtrack("report", "paper", "thruster-fault", "--out", "comparison.html", "--quiet")
    (OUT / "steep.toml").write_text(
        'name = "steep"\n[simulation]\nduration = 30.0\npitch_limit_deg = 5.0\n'
    )
    auvtrack("run", "steep.toml", "--out", "steep", "--quiet", "--no-report")
    auvtrack("report", "steep", "--out", "steep.html", "--quiet")
    (OUT / "hostile.toml").write_text(
        f"name = {json.dumps(HOSTILE_NAME)}\ndescription = {json.dumps(HOSTILE_DESCRIPTION)}\n"
        "[simulation]\nduration = 25.0\n"
    )
    auvtrack("run", "hostile.toml", "--out", "hostile", "--quiet")
    # Hostile keys: a metric name and a column name holding markup.
    keys = OUT / "hostile-keys"
    shutil.rmtree(keys, ignore_errors=True)
    shutil.copytree(OUT / "hostile", keys)
    metrics = json.loads((keys / "metrics.json").read_text())
    metrics["adrc"][HOSTILE_KEY] = 1.5
    (keys / "metrics.json").write_text(json.dumps(metrics))
    csv = (keys / "adrc.csv").read_text().split("\n", 1)
    (keys / "adrc.csv").write_text(csv[0].replace("dpsie_star", HOSTILE_COLUMN) + "\n" + csv[1])
    # A hostile folder that is consistent with itself: the report refuses
    # files whose SHA-256 is not the manifest's, so the edits are sealed.
    manifest = json.loads((keys / "manifest.json").read_text())
    for name in ["metrics.json", "adrc.csv"]:
        manifest["sha256"][name] = hashlib.sha256((keys / name).read_bytes()).hexdigest()
    (keys / "manifest.json").write_text(json.dumps(manifest))
    auvtrack("report", "hostile-keys", "--out", "hostile-keys.html", "--quiet")
    return OUT


@pytest.fixture(scope="session")
def browser():
    with sync_playwright() as p:
        # SwiftShader as the GL of the GPU process: the page is composited
        # and its canvases drawn through the same GPU pipeline a desktop
        # browser uses, here in software (the slower path; nothing skipped).
        b = p.chromium.launch(
            executable_path=CHROMIUM,
            args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
        )
        yield b
        b.close()


def open_report(browser, path, shot):
    """Open `path` with the network blocked; return (page, problems, requests)."""
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    problems, requests = [], []

    def block(route):
        requests.append(route.request.url)
        route.abort()

    page.route("http*://**", block)
    page.route("ws*://**", block)
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(f"uncaught: {e}"))
    page.goto(path.as_uri())
    page.wait_for_selector("body[data-drawn]", timeout=15000)
    page.wait_for_timeout(300)
    page.screenshot(path=str(OUT / shot), full_page=True)
    return page, problems, requests


def coloured_pixels(page, i):
    """Pixels of chart i's canvas in a run or end colour (axes, grid and text are grey)."""
    return page.evaluate(
        """(i) => {
          const c = document.querySelector('#chart-' + i + ' canvas');
          if (!c || !c.width) return -1;
          const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
          let n = 0;
          for (let k = 0; k < d.length; k += 4) {
            const [r, g, b, a] = [d[k], d[k + 1], d[k + 2], d[k + 3]];
            if (a > 0 && Math.max(r, g, b) - Math.min(r, g, b) > 60) n++;
          }
          return n;
        }""",
        i,
    )


def check_drawn(page):
    """Every chart of the page's data exists and has drawn; returns the chart kinds."""
    specs = page.evaluate("JSON.parse(document.getElementById('report-data').textContent).charts")
    assert page.get_attribute("body", "data-drawn") == "yes"
    for i, spec in enumerate(specs):
        host = page.locator(f"#chart-{i}")
        assert host.count() == 1, f"chart {i} ({spec.get('title')}) has no element"
        kind = spec["kind"]
        if kind not in ("time", "xy", "scatter", "plane", "path3d"):
            pytest.fail(f"unknown chart kind {kind}")
        coloured = coloured_pixels(page, i)
        assert coloured > 100, f"{kind} chart {i} '{spec.get('title')}' drew {coloured} coloured pixels"
    return [s["kind"] for s in specs]


def check_path_views(page, kinds):
    """The 3-D view turns when dragged and zooms on the wheel; a plane view
    reads out the point under the mouse."""
    i = kinds.index("path3d")
    canvas = page.locator(f"#chart-{i} canvas")
    canvas.scroll_into_view_if_needed()
    before = canvas.screenshot()
    box = canvas.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 120, y + 40, steps=6)
    page.mouse.up()
    page.wait_for_timeout(100)
    turned = canvas.screenshot()
    assert turned != before, "dragging does not rotate the 3-D view"
    page.mouse.wheel(0, -400)
    page.wait_for_timeout(100)
    assert canvas.screenshot() != turned, "the wheel does not zoom the 3-D view"
    assert coloured_pixels(page, i) > 100, "the turned 3-D view shows no paths"
    # The view from above (north up, east right): sweeping the mouse from
    # left to right across its middle meets the paths at growing east y.
    j = kinds.index("plane")
    assert "north up, east right" in specs_title(page, j)
    plane = page.locator(f"#chart-{j} canvas")
    box = plane.bounding_box()
    readout = page.locator(f"#chart-{j} .readout")
    found = []
    for k in range(1, 100):
        page.mouse.move(box["x"] + box["width"] * k / 100, box["y"] + box["height"] / 2)
        page.wait_for_timeout(15)
        text = readout.text_content().strip()
        if text:
            found.append(text)
    assert found, "no readout anywhere across the x-y view"
    for text in found:
        assert text.startswith(("ADRC: ", "SMC: ", "reference p_d: ")) and text.endswith(" m"), text
    east = [float(re.search(r"y = (\S+) m", t).group(1)) for t in found]
    assert east[-1] > east[0] + 10, f"east y along the sweep: {east}"


def specs_title(page, i):
    return page.evaluate(f"JSON.parse(document.getElementById('report-data').textContent).charts[{i}].title")


def check_clean(problems, requests, page):
    assert not problems, "\n".join(problems)
    assert not requests, f"network requests: {requests}"
    ms = int(page.get_attribute("body", "data-drawn-ms"))
    assert ms <= DRAW_BROKEN_MS, f"drawn after {ms} ms: the page is broken"
    load = os.getloadavg()[0] / (os.cpu_count() or 1)
    # The first frame on screen (after the screenshot, so it has been painted).
    fcp = page.evaluate(
        "Math.round((performance.getEntriesByName('first-contentful-paint')[0] || {startTime: -1}).startTime)"
    )
    print(
        f"  opened and drawn in {ms} ms (target {DRAW_TARGET_MS} ms; first contentful paint {fcp} ms;"
        f" load average per core {load:.1f})"
    )
    return ms


def check_metrics(page, folder, runs):
    metrics = json.loads((folder / "metrics.json").read_text())
    cells = page.evaluate(
        """() => Array.from(document.querySelectorAll('td[data-metric][data-run]'))
             .map(td => [td.dataset.run, td.dataset.metric, td.dataset.value, td.textContent])"""
    )
    table = {(int(r), m): (v, t) for r, m, v, t in cells}
    for index, controller in runs:
        for name, value in metrics[controller].items():
            if value is None and (index, name) not in table:
                continue  # a metric no run of the page has a value of is left out
            raw, text = table[(index, name)]
            if isinstance(value, bool):
                assert raw == str(value).lower() and text == ("yes" if value else "no"), name
            elif value is None:
                assert text == "—", name
            else:
                assert float(raw) == value, f"{controller}.{name}: {raw} != {value}"
                assert text == significant(value), f"{controller}.{name}: '{text}' != '{significant(value)}'"
    return len(table)


def test_paper(folders, browser):
    page, problems, requests = open_report(browser, folders / "paper" / "report.html", "paper.png")
    kinds = check_drawn(page)
    ms = check_clean(problems, requests, page)
    assert kinds.count("time") >= 30 and "path3d" in kinds and kinds.count("plane") == 2
    check_path_views(page, kinds)
    assert not problems, problems
    n = check_metrics(page, folders / "paper", [(0, "adrc"), (1, "smc")])
    size = (folders / "paper" / "report.html").stat().st_size
    assert size <= 3 * 1024 * 1024, f"paper report is {size} bytes"
    print(f"paper: {len(kinds)} charts drawn in {ms} ms, {n} metric cells, {size} bytes")
    page.close()


def test_thruster_fault(folders, browser):
    page, problems, requests = open_report(
        browser, folders / "thruster-fault" / "report.html", "thruster-fault.png"
    )
    kinds = check_drawn(page)
    ms = check_clean(problems, requests, page)
    check_metrics(page, folders / "thruster-fault", [(0, "adrc"), (1, "smc")])
    markers = page.evaluate("JSON.parse(document.getElementById('report-data').textContent).markers")
    assert [m["t"] for m in markers] == [60.0, 100.0, 110.0], markers
    titles = page.evaluate("Array.from(document.querySelectorAll('.u-title')).map(e => e.textContent)")
    assert "surge force τu: applied, commanded dashed" in titles
    legend = page.evaluate("Array.from(document.querySelectorAll('.u-legend .u-label')).map(e => e.textContent)")
    assert "ADRC commanded" in legend, "commanded inputs drawn"
    print(f"thruster-fault: {len(kinds)} charts in {ms} ms")
    page.close()


def test_campaign(folders, browser):
    page, problems, requests = open_report(browser, folders / "paper-mc" / "report.html", "paper-mc.png")
    kinds = check_drawn(page)
    ms = check_clean(problems, requests, page)
    assert kinds.count("time") == 2 and kinds.count("xy") == 6 and kinds.count("scatter") == 1
    summary = json.loads((folders / "paper-mc" / "summary.json").read_text())
    cells = page.evaluate(
        """() => Array.from(document.querySelectorAll('td[data-controller][data-metric]'))
             .map(td => [td.dataset.controller, td.dataset.metric, td.dataset.value, td.textContent])"""
    )
    table = {(c, m): (v, t) for c, m, v, t in cells}
    for controller, stats in summary["controllers"].items():
        for name, s in stats["metrics"].items():
            raw, text = table[(controller, name)]
            if s["median"] is None:
                continue
            assert float(raw) == s["median"], (controller, name)
            assert text.startswith(f"{significant(s['median'])} [{significant(s['p5'])}, "), (controller, name, text)
        share = page.text_content(f'td[data-controller="{controller}"][data-share="finished"]')
        assert share == f"{significant(100 * stats['finished'] / stats['runs'])} %"
    # Choosing another parameter redraws the scatter.
    scatter = kinds.index("scatter")
    page.select_option("select >> nth=0", index=0)
    page.wait_for_timeout(200)
    assert coloured_pixels(page, scatter) > 100, "the scatter is empty after choosing a parameter"
    assert not problems, problems
    print(f"paper-mc: {len(kinds)} charts in {ms} ms")
    page.close()


def test_comparison(folders, browser):
    page, problems, requests = open_report(browser, folders / "comparison.html", "comparison.png")
    kinds = check_drawn(page)
    ms = check_clean(problems, requests, page)
    legend = page.evaluate("Array.from(document.querySelectorAll('.u-legend .u-label')).map(e => e.textContent)")
    for label in ["paper · ADRC", "paper · SMC", "thruster-fault · ADRC", "thruster-fault · SMC"]:
        assert label in legend, label
    check_metrics(page, folders / "paper", [(0, "adrc"), (1, "smc")])
    check_metrics(page, folders / "thruster-fault", [(2, "adrc"), (3, "smc")])
    # Dragging across time in one panel zooms every time panel.
    before = page.evaluate("window.auvtrackTimeRanges()")
    assert len(before) >= 30
    over = page.locator(".uplot .u-over").nth(3)
    over.scroll_into_view_if_needed()
    box = over.bounding_box()
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + 2, y)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] * 0.05, y, steps=5)
    page.mouse.move(box["x"] + box["width"] * 0.1, y, steps=5)
    page.mouse.up()
    page.wait_for_timeout(300)
    after = page.evaluate("window.auvtrackTimeRanges()")
    assert after[0][1] < 0.5 * before[0][1], f"zoomed: {before[0]} -> {after[0]}"
    assert all(r == after[0] for r in after), "every time axis follows"
    page.screenshot(path=str(OUT / "comparison-zoomed.png"), full_page=False)
    assert not problems, problems
    print(f"comparison: {len(kinds)} charts in {ms} ms")
    page.close()


def test_early_end(folders, browser):
    page, problems, requests = open_report(browser, folders / "steep.html", "steep.png")
    check_drawn(page)
    check_clean(problems, requests, page)
    early = page.evaluate("Array.from(document.querySelectorAll('td.early')).map(e => e.textContent)")
    assert any(e.startswith("ended early at t = ") and "pitch_limit" in e for e in early), early
    manifest = json.loads((folders / "steep" / "manifest.json").read_text())
    ended = [c for c, r in manifest["runs"].items() if r["end"] != "finished"]
    check_metrics(page, folders / "steep", [(i, c) for i, c in enumerate(manifest["runs"])])
    assert ended
    page.close()


def test_hostile_scenario_text_stays_text(folders, browser):
    page, problems, requests = open_report(browser, folders / "hostile" / "report.html", "hostile.png")
    check_drawn(page)
    check_clean(problems, requests, page)
    assert page.evaluate("window.__xss") is None, "a script of the scenario ran"
    assert page.evaluate("document.querySelectorAll('img').length") == 0
    assert page.evaluate("document.querySelectorAll('a[href^=\"javascript\"]').length") == 0
    assert page.evaluate("document.scripts.length") == 3
    assert HOSTILE_NAME in page.text_content("h1")
    assert HOSTILE_DESCRIPTION in page.text_content("#facts")
    assert HOSTILE_DESCRIPTION in page.text_content("#scenario-0")
    page.close()


def test_hostile_keys_stay_text(folders, browser):
    page, problems, requests = open_report(browser, folders / "hostile-keys.html", "hostile-keys.png")
    check_drawn(page)
    check_clean(problems, requests, page)
    assert page.evaluate("window.__xss") is None, "a script of the folder ran"
    assert page.evaluate("document.querySelectorAll('img').length") == 0
    assert page.evaluate("document.scripts.length") == 3
    assert HOSTILE_KEY in page.text_content("#metrics")
    titles = page.evaluate("Array.from(document.querySelectorAll('.u-title')).map(e => e.textContent)")
    assert HOSTILE_COLUMN in titles, "the column is shown as a panel titled with its name"
    page.close()
