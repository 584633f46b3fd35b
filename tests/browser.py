"""Load a page in headless Chromium and read back what it showed: the images (loaded or not,
their sizes), its title, the length of its text, script errors and console messages."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

CHECK = """<script>
window.__errors = [];
window.addEventListener('error', e => window.__errors.push(
  'error: ' + (e.message || (e.target && (e.target.src || e.target.tagName)))), true);
window.addEventListener('load', () => {
  const imgs = Array.from(document.images);
  const bad = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt || i.src);
  const sizes = imgs.map(i => [i.naturalWidth, i.naturalHeight]);
  const d = document.createElement('pre'); d.id = '__check';
  d.textContent = JSON.stringify({images: imgs.length, bad: bad, sizes: sizes,
                                  title: document.title, text: document.body.innerText.length,
                                  errors: window.__errors});
  document.body.appendChild(d);
});
</script>"""


def chromium() -> str | None:
    """The path of a Chromium found on the PATH, else ``None``."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def browser_check(page: Path, tmp_path: Path, what: str = "page") -> dict:
    """Load ``page`` (a copy beside it, with the checking script) in headless Chromium; skip
    the test where there is no Chromium.  Returns the script's findings and, as
    ``console``, the console lines Chromium logged."""
    browser = chromium()
    if browser is None:
        pytest.skip(f"Chromium is not installed (apt-get install chromium): the {what}'s "
                    "browser check is skipped")
    checked = page.with_name(f"__checked_{page.name}")
    checked.write_text(page.read_text().replace("<head>", "<head>" + CHECK, 1))
    cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu",
           "--disable-background-networking", "--enable-logging=stderr", "--v=0",
           f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=5000",
           "--dump-dom", checked.as_uri()]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    finally:
        checked.unlink()
    found = re.search(r'<pre id="__check">(.*?)</pre>', done.stdout, re.S)
    assert found, f"no check result: {done.stderr[-2000:]}"
    out = json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    out["console"] = [ln for ln in done.stderr.splitlines() if ":CONSOLE" in ln]
    return out
