"""Debian's chromium, headless and offline, for the tests that open a page in a real browser."""
import shutil
import subprocess

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
SKIP = ("chromium is not installed (apt-get install -y chromium; .ci/run installs it): the browser test cannot run")


def chromium(profile, *args):
    """Run headless chromium with networking features off and every host unresolvable."""
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={profile}", "--host-resolver-rules=MAP * ~NOTFOUND", "--virtual-time-budget=15000"]
    done = subprocess.run([CHROMIUM, *flags, *args], capture_output=True, text=True, timeout=90)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout
