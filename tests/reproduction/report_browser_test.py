#!/usr/bin/env python3
"""report.html of `platoon reproduce --quick` as a reader's browser shows it.

Opens the page in headless Debian chromium and checks the DOM the browser built: the summary
line, a table with the right number of rows in every section (counted against report.json,
the figures' .params.json and the CSV data), every figure an <img> that decoded
(naturalWidth > 0, recorded by the page's own script), no Markdown syntax in the visible text,
no resource from the network, and no horizontal overflow of the page on a narrow screen.
Saves a screenshot. Exits 77 (CTest's SKIP_RETURN_CODE) only when chromium is absent.

usage: report_browser_test.py --platoon PATH [--screenshot PNG] [--keep DIR]
"""

import argparse
import csv
import html.parser
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile

SKIP = 77
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)


def find_chromium():
    for name in ("chromium", "/usr/bin/chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def chromium(browser, profile, *args):
    cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", "--hide-scrollbars", "--user-data-dir=" + profile, *args]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    if run.returncode != 0:
        sys.exit(f"chromium failed ({run.returncode}): {' '.join(cmd)}\n{run.stderr[-2000:]}")
    return run.stdout


class Dom(html.parser.HTMLParser):
    """The parts of the dumped DOM the checks need."""

    def __init__(self):
        super().__init__()
        self.sections = []       # stack of open <section> ids
        self.tables = {}         # table id -> {"section": id, "rows": body rows}
        self.table = None
        self.in_body_rows = False
        self.images = []         # attribute dicts of <img>
        self.links = []          # href of <a>
        self.ids = set()
        self.body = {}
        self.summary = None      # attributes of #summary
        self.summary_text = ""
        self.in_summary = False
        self.hidden = 0          # depth inside <script>/<style>
        self.text = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "section":
            self.sections.append(a.get("id", ""))
        elif tag == "table":
            self.table = a.get("id", "")
            self.tables[self.table] = {"section": self.sections[-1] if self.sections else "",
                                       "rows": 0}
        elif tag == "tbody":
            self.in_body_rows = True
        elif tag == "tr" and self.in_body_rows and self.table is not None:
            self.tables[self.table]["rows"] += 1
        elif tag == "img":
            self.images.append(a)
        elif tag == "a":
            self.links.append(a.get("href", ""))
        elif tag == "body":
            self.body = a
        elif tag in ("script", "style"):
            self.hidden += 1
        if a.get("id") == "summary":
            self.summary = a
            self.in_summary = True

    def handle_endtag(self, tag):
        if tag == "section" and self.sections:
            self.sections.pop()
        elif tag == "tbody":
            self.in_body_rows = False
        elif tag == "table":
            self.table = None
        elif tag in ("script", "style"):
            self.hidden -= 1
        elif tag == "p" and self.in_summary:
            self.in_summary = False

    def handle_data(self, data):
        if self.hidden == 0:
            self.text.append(data)
        if self.in_summary:
            self.summary_text += data


def parse(dom_text):
    dom = Dom()
    dom.feed(dom_text)
    return dom


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", head[16:24])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--platoon", required=True)
    ap.add_argument("--screenshot", help="where to save the screenshot (PNG)")
    ap.add_argument("--keep", help="run the reproduction in DIR and keep it")
    args = ap.parse_args()

    browser = find_chromium()
    if browser is None:
        print("SKIP: chromium is not installed (Debian package chromium)")
        return SKIP

    work = tempfile.mkdtemp(prefix="platoon-report-browser-")
    try:
        out = args.keep or os.path.join(work, "r")
        run = subprocess.run([args.platoon, "reproduce", "--quick", "--out", out],
                             capture_output=True, text=True, timeout=600)
        if run.returncode != 0:
            sys.exit(f"reproduce --quick exited {run.returncode}:\n{run.stderr}")
        url = "file://" + os.path.abspath(os.path.join(out, "report.html"))
        load = ["--run-all-compositor-stages-before-draw", "--virtual-time-budget=5000"]

        dom_text = chromium(browser, os.path.join(work, "p1"), *load, "--window-size=1200,2000",
                            "--dump-dom", url)
        dom = parse(dom_text)
        report = json.load(open(os.path.join(out, "report.json"), encoding="utf-8"))

        # The verdict at the top, in words and marks as well as colour.
        s = report["summary"]
        ran = s["passed"] + s["failed"]
        check(dom.summary is not None, "no #summary element")
        if dom.summary is not None:
            expected = (f"✔ {s['passed']} of {ran} checks pass" if s["failed"] == 0
                        else f"✗ {s['failed']} of {ran} checks fail")
            check(dom.summary_text.startswith(expected),
                  f"summary reads {dom.summary_text!r}, expected {expected!r}...")
            check(("fail" if s["failed"] else "pass") in dom.summary.get("class", "").split(),
                  f"summary class {dom.summary.get('class')!r}")
            if s["not_checked"]:
                check(f"{s['not_checked']} more not checked" in dom.summary_text,
                      "summary does not count the not-checked checks")

        # Every section's table, with the number of rows its data give.
        def rows(table_id, section, expected):
            t = dom.tables.get(table_id)
            check(t is not None, f"no table #{table_id}")
            if t is not None:
                check(t["section"] == section,
                      f"table #{table_id} is in section {t['section']!r}, not {section!r}")
                check(t["rows"] == expected,
                      f"table #{table_id} has {t['rows']} rows, expected {expected}")

        rows("checks-table", "checks", len(report["checks"]))
        with open(os.path.join(out, "relative_erros_comp.csv"), newline="") as f:
            rows("predictions-table", "predicted-vs-measured", len(list(csv.reader(f))) - 1)
        rows("runtimes-table", "run-times", len(report["figures"]))
        figure_sections = [sid for sid in {t["section"] for t in dom.tables.values()}
                           if sid.startswith("fig-")]
        # The paper's eight figures and the six beyond it (hinfScaling, bodeOpt, spreadMC,
        # presetsBraking, delayCritical, delayHeadway).
        check(len(figure_sections) == 14, f"{len(figure_sections)} figure sections with tables")
        for name in report["figures"]:
            section = next((t["section"] for tid, t in dom.tables.items()
                            if tid == "params-" + name), None)
            check(section is not None and section.startswith("fig-"),
                  f"figure {name}: no parameter table in a figure section")
            if section is None:
                continue
            params = json.load(open(os.path.join(out, name + ".params.json"), encoding="utf-8"))
            rows("params-" + name, section, len(params))
            own = sum(1 for c in report["checks"] if c["figure"] == name)
            if own:
                rows("checks-" + name, section, own)
            else:
                check("checks-" + name not in dom.tables, f"empty checks table for {name}")
        check(len(dom.tables) == 3 + 14 + sum(1 for n in report["figures"]
                                             if any(c["figure"] == n for c in report["checks"])),
              f"unexpected tables: {sorted(dom.tables)}")

        # Every figure embedded and decoded.
        check(len(dom.images) == 16, f"{len(dom.images)} images, expected 16")
        for img in dom.images:
            check(img.get("src", "").startswith("data:image/png;base64,"),
                  f"image {img.get('alt')!r} is not embedded")
            check(int(img.get("data-natural-width", "0")) > 0,
                  f"image {img.get('alt')!r} did not load (naturalWidth "
                  f"{img.get('data-natural-width')!r})")
        check(dom.body.get("data-images-checked") == "true", "the page script did not run")

        # Rendered, self-contained: no Markdown syntax shown, nothing fetched from the network.
        visible = "".join(dom.text)
        for raw in ("|---", "## ", "**", "![", "]("):
            check(raw not in visible, f"raw Markdown {raw!r} in the visible text")
        check("nan" not in visible.split(), "nan printed")
        for ref in [i.get("src", "") for i in dom.images] + dom.links:
            check(not ref.startswith(("http:", "https:", "//")), f"network reference {ref[:60]}")
        for link in dom.links:
            if link.startswith("#"):
                check(link[1:] in dom.ids, f"dangling anchor {link}")
            else:
                check(os.path.exists(os.path.join(out, link)), f"link to a missing file {link}")

        # A narrow screen (headless chromium is at least 500 px wide): wide tables scroll inside
        # their box, the page does not.
        narrow = parse(chromium(browser, os.path.join(work, "p2"), *load,
                                "--window-size=500,900", "--dump-dom", url))
        scroll = int(narrow.body.get("data-scroll-width", "0"))
        viewport = int(narrow.body.get("data-viewport-width", "0"))
        check(0 < viewport <= 520, f"narrow viewport width {viewport}")
        check(scroll <= viewport, f"page wider than a narrow screen: {scroll} > {viewport}")

        shot = args.screenshot or os.path.join(work, "report.png")
        chromium(browser, os.path.join(work, "p3"), *load, "--window-size=1200,2000",
                 "--screenshot=" + os.path.abspath(shot), url)
        size = png_size(shot) if os.path.exists(shot) else None
        check(size == (1200, 2000), f"screenshot size {size}")
    finally:
        shutil.rmtree(work, ignore_errors=True)

    for f in failures:
        print("FAIL:", f)
    if failures:
        return 1
    print(f"report.html: summary, {len(dom.tables)} tables, {len(dom.images)} images checked")
    return 0


if __name__ == "__main__":
    sys.exit(main())
