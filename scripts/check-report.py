#!/usr/bin/env python3
"""Opens a viewplan report.html in headless Chromium, checks that it loads with no console
errors and that every image is present (decoded, non-zero size) and the coverage plot is there,
and saves a screenshot.

usage: scripts/check-report.py REPORT.html SCREENSHOT.png
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

CHECK = r"""<script>
window.__errors = [];
const origError = console.error;
console.error = function(...a) { window.__errors.push(a.join(' ')); origError.apply(console, a); };
window.addEventListener('error', e => window.__errors.push('error: ' + (e.message || (e.target && e.target.src) || 'resource')), true);
window.addEventListener('load', () => {
  const imgs = Array.from(document.images);
  const broken = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt);
  const out = {images: imgs.length, broken: broken, svgs: document.querySelectorAll('svg').length,
               errors: window.__errors, title: document.title};
  const pre = document.createElement('pre');
  pre.id = 'viewplan-check';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>"""

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars"]


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    sys.exit("check-report: no chromium found (apt-get install chromium)")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    report, shot = sys.argv[1], sys.argv[2]
    html = open(report, encoding="utf-8").read()
    with tempfile.TemporaryDirectory() as tmp:
        probe = os.path.join(tmp, "probe.html")
        with open(probe, "w", encoding="utf-8") as f:
            f.write(html.replace("<head>", "<head>" + CHECK, 1))
        profile = os.path.join(tmp, "profile")
        common = [chromium(), *FLAGS, f"--user-data-dir={profile}", "--virtual-time-budget=10000"]
        dom = subprocess.run(common + ["--dump-dom", "file://" + probe], capture_output=True,
                             text=True, timeout=180)
        m = re.search(r'<pre id="viewplan-check">(.*?)</pre>', dom.stdout, re.S)
        if not m:
            sys.exit("check-report: the page did not finish loading\n" + dom.stderr[-2000:])
        result = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&")
                            .replace("&lt;", "<").replace("&gt;", ">"))
        problems = []
        if result["errors"]:
            problems.append(f"console errors: {result['errors']}")
        if result["broken"]:
            problems.append(f"images not shown: {result['broken']}")
        if result["images"] < 5:
            problems.append(f"only {result['images']} images (expected 4 views + 1 per pose)")
        if result["svgs"] < 1:
            problems.append("the coverage plot (SVG) is missing")
        shot_run = subprocess.run(common + ["--window-size=1280,2400", f"--screenshot={os.path.abspath(shot)}",
                                            "file://" + os.path.abspath(report)],
                                  capture_output=True, text=True, timeout=180)
        if not os.path.exists(shot) or os.path.getsize(shot) == 0:
            problems.append("no screenshot was written\n" + shot_run.stderr[-2000:])
    if problems:
        sys.exit("check-report: " + "; ".join(problems))
    print(f"check-report: ok — {result['images']} images, {result['svgs']} SVG, no console errors; "
          f"screenshot {shot}")


if __name__ == "__main__":
    main()
