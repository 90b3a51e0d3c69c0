"""The static results site of an archive: a leaderboard per problem class whose numbers follow from the stored
cells, a page per solver, links that all resolve, and the pages open offline in a real browser."""
import re

import pandas as pd
import pytest

from roverbench.bench.cli.main import main
from roverbench.bench.results import archive
from support.browser import CHROMIUM, SKIP, chromium
from support.multi_store import cells, meta_of, without_figures, write
from support.report_store import install_fake_problems

TAU = 1e-3      # the report's default τ


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """An archive of 'mine' (quasi-newton, sa) and 'suite' (sqp, a little faster) and its site, built once; (site
    dir, both stores' raw runs)."""
    tmp_path = tmp_path_factory.mktemp("site")
    mine = write(tmp_path / "mine", cells(["quasi-newton", "sa"], "m:"), meta_of("mine"))
    suite = write(tmp_path / "suite", cells(["sqp"], "s:", lambda r: r.assign(mission_time=r["mission_time"] * 0.999)),
                  meta_of("suite"))
    for store in (mine, suite):
        archive.add(tmp_path / "a", store)
    with pytest.MonkeyPatch.context() as patch:
        install_fake_problems(patch)
        without_figures(patch)
        assert main(["archive", "site", "--archive", str(tmp_path / "a")]) == 0
    raw = pd.concat([pd.read_parquet(mine / "runs"), pd.read_parquet(suite / "runs")], ignore_index=True)
    return tmp_path / "a" / "site", raw


def rows_of(html):
    """The leaderboard rows of a page as lists of cell texts."""
    body = html.split("<tbody>", 1)[1].split("</tbody>", 1)[0]
    return [[re.sub(r"<[^>]+>", "", c) for c in re.findall(r"<td>(.*?)</td>", row)]
            for row in re.findall(r"<tr>(.*?)</tr>", body)]


def test_the_leaderboard_follows_from_the_stored_cells(site):
    out, raw = site
    assert raw["feasible"].all()
    f_l = raw.groupby(["terrain_seed", "n"])["mission_time"].transform("min")
    target = f_l + TAU * (raw["straight_time"] - f_l)
    raw = raw.assign(ok=raw["feasible"] & (raw["mission_time"] <= target), gap=(raw["mission_time"] - f_l) / f_l)
    expected = {solver: [str(len(rows)), f"{rows['ok'].mean() * 100:.2f}", f"{rows['gap'].median() * 100:.2f}"]
                for solver, rows in raw.groupby("solver")}
    rows = rows_of((out / "index.html").read_text())
    assert [r[0] for r in rows] == ["sqp", "quasi-newton", "sa"]
    assert {r[0]: r[1:4] for r in rows} == expected
    assert rows[0][2] == "100.00"            # sqp found every f_L


def test_every_link_resolves_and_each_solver_has_a_page(site):
    out, _ = site
    for page in [out / "index.html", *(out / "solvers").glob("*.html")]:
        for href in re.findall(r'href="([^"]+)"', page.read_text()):
            assert (page.parent / href).resolve().is_file(), (page, href)
    assert sorted(p.name for p in (out / "solvers").glob("*.html")) == ["quasi-newton.html", "sa.html", "sqp.html"]
    solver = (out / "solvers" / "sa.html").read_text()
    assert [r[0] for r in rows_of(solver)] == ["N = 3", "N = 6"] and "reports/mine/index.html" in solver
    assert (out / "reports" / "suite" / "index.html").is_file()


@pytest.mark.skipif(CHROMIUM is None, reason=SKIP)
def test_the_site_opens_offline_in_a_browser(site, tmp_path):
    out, _ = site
    dom = chromium(tmp_path / "profile", "--dump-dom", (out / "index.html").as_uri())
    assert 'id="class-smooth"' in dom and "solvers/sqp.html" in dom and "http" not in dom.replace(
        "http-equiv", "")
