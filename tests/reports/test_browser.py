"""index.html in a real headless browser (Debian's chromium): offline, every image loads, the findings block is
shown first and no text mentions issues; takes a screenshot."""
import re

import pytest

from support.browser import CHROMIUM, SKIP, chromium

CHECK = """<script>
window.addEventListener("load", () => {
  const lines = [...document.images].map(i => `IMG ${i.getAttribute("src")} ${i.complete} ${i.naturalWidth}`);
  lines.push(...performance.getEntriesByType("resource").map(r => `RES ${r.name}`));
  const found = document.getElementById("findings");
  lines.push(...(found ? [...found.querySelectorAll("li")] : []).map(li => `FINDING ${li.innerText}`));
  lines.push(`FIRST ${document.querySelector("h1 ~ section, h1 ~ p, h1 ~ nav").id || "none"}`);
  lines.push(`ISSUE ${/issue/i.test(document.body.innerText)}`);
  const pre = document.createElement("pre"); pre.id = "img-check"; pre.textContent = lines.join("\\n");
  document.body.appendChild(pre);
});
</script></body>"""


@pytest.mark.skipif(CHROMIUM is None, reason=SKIP)
def test_every_image_loads_offline_and_a_screenshot_is_taken(full_report, tmp_path):
    out = full_report.copy_to(tmp_path / "report")
    figures = [a.name for a in full_report.artifacts.values() if a.kind == "figure" and not a.skipped]
    # the same page with a probe appended that writes every image's naturalWidth and every fetch into the DOM
    (out / "check.html").write_text((out / "index.html").read_text().replace("</body>", CHECK))
    dom = chromium(tmp_path / "profile-a", "--dump-dom", (out / "check.html").as_uri())
    probe = re.search(r'<pre id="img-check">(.*?)</pre>', dom, flags=re.S)
    assert probe, "the probe did not run: " + dom[-500:]
    images = re.findall(r"^IMG (\S+) (\w+) (\d+)$", probe.group(1), flags=re.M)
    assert sorted(src for src, _, _ in images) == sorted(f"{name}.png" for name in figures)
    assert all(complete == "true" and int(width) > 300 for _, complete, width in images), images
    # chromium lists no file:// resources; anything else is a fetch
    fetched = re.findall(r"^RES (\S+)$", probe.group(1), flags=re.M)
    assert all(url.startswith("file://") for url in fetched), fetched
    findings = re.findall(r"^FINDING (.+)$", probe.group(1), flags=re.M)
    assert len(findings) == 6 and findings[0].startswith("At N = 6 waypoints, interior-point, sqp, active-set and "
                                                         "quasi-newton end more than 0.1 % slower"), findings
    assert "FIRST findings" in probe.group(1)                  # the first thing under the title
    assert "ISSUE false" in probe.group(1)                     # no page text mentions issues
    shot = tmp_path / "screenshot.png"
    chromium(tmp_path / "profile-b", f"--screenshot={shot}", "--window-size=1280,2400", (out / "index.html").as_uri())
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 50_000
