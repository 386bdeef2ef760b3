"""The HTML report as a browser shows it: `swimfit report` pages rendered by
headless Chromium (Debian's `chromium`) to PNG on a desktop and a phone width,
and printed to PDF on A4. Each render must not be blank, must show the
figures (pixels of their line colour), and the print must take one page per
section. Skipped, and saying so, where chromium is not installed.

Run by ctest (tests/CMakeLists.txt) with SWIMFIT_CLI set; from the
repository root.
"""

import os
import re
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("SWIMFIT_CLI", os.path.join(ROOT, "build", "swimfit"))
CHROMIUM = os.environ.get("SWIMFIT_CHROMIUM") or shutil.which("chromium") or shutil.which(
    "chromium-browser")
FIGURE_BLUE = (0x1F, 0x5F, 0xBF)  # the model's line colour in plotting/html_report.cpp
RECORD_RED = (0xC0, 0x39, 0x2B)  # the records' dots

pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="chromium is not installed: the HTML render is not checked "
    "(apt-get install chromium; .ci/run installs it)")


def colours(path, box=None):
    """(width, height, {(r, g, b): pixel count}) of a PNG, or of the `box`
    (left, top, right, bottom) of it (Pillow, Debian python3-pil)."""
    from PIL import Image

    with Image.open(path) as image:
        rgb = image.convert("RGB")
        if box:
            rgb = rgb.crop(box)
        w, h = rgb.size
        return w, h, {c: n for n, c in rgb.getcolors(maxcolors=w * h)}


def near(pixel, colour, tolerance=10):
    return all(abs(p - c) <= tolerance for p, c in zip(pixel, colour))


def count(histogram, test):
    return sum(n for c, n in histogram.items() if test(c))


def chromium(*args):
    r = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
                        "--hide-scrollbars", "--no-first-run", *args],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    d = tmp_path_factory.mktemp("render")
    fit = d / "fit.json"
    out = subprocess.run([CLI, "fit", "--records", "records/wr2025_women_freestyle_lcm.csv",
                          "--model", "aerobic-turns", "--json"], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout
    fit.write_text(out)
    html = d / "report.html"
    subprocess.run([CLI, "report", str(fit), "--html", str(html), "--pool", "25m"], cwd=ROOT,
                   check=True, capture_output=True)
    return d, html


@pytest.mark.parametrize("width,height", [(1000, 4200), (390, 6000)])
def test_the_page_renders_with_its_figures(report, width, height):
    d, html = report
    png = d / f"shot_{width}.png"
    chromium(f"--screenshot={png}", f"--window-size={width},{height}", html.as_uri())
    w, h, histogram = colours(str(png))
    assert (w, h) == (width, height)
    ink = count(histogram, lambda c: min(c) < 200) / (w * h)
    assert ink > 0.01, f"the page is blank ({ink:.4f} of the pixels are ink)"
    assert count(histogram, lambda c: near(c, FIGURE_BLUE)) > 200, \
        "no model line: the figures did not render"
    assert count(histogram, lambda c: near(c, RECORD_RED)) > 50, \
        "no record dots: the figures did not render"
    # Nothing wider than the window: the rightmost column of the phone page
    # is background (wide tables scroll inside their boxes instead).
    if width == 390:
        _, _, edge = colours(str(png), (w - 1, 0, w, h))
        assert count(edge, lambda c: not near(c, (255, 255, 255), 3)) == 0


def test_each_section_prints_on_one_a4_page(report):
    d, html = report
    pdf = d / "report.pdf"
    chromium(f"--print-to-pdf={pdf}", "--no-pdf-header-footer", html.as_uri())
    data = pdf.read_bytes()
    pages = len(re.findall(rb"/Type\s*/Page(?!s)", data))
    sections = html.read_text().count("<section")
    assert pages == sections == 5
    # A4: 595 x 842 points.
    box = re.search(rb"/MediaBox\s*\[\s*0\s+0\s+([\d.]+)\s+([\d.]+)\s*\]", data)
    assert box and abs(float(box.group(1)) - 595.0) < 2 and abs(float(box.group(2)) - 842.0) < 2
