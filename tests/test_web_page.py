"""The planner web page: its files as the service serves them, and the page in headless
Chromium (Debian's ``chromium``, driven by Playwright) against the real service.

The browser tests load the example network, filter and sort the table, open a
curve, run a what-if and check its numbers against ``POST /risk`` called
directly, open the plan view and the model view, and see what the page says
without a network or a plan.  A screenshot of each view is written to
``$MAGICWEAR_ARTEFACTS`` when set, else to ``web_page_screenshots`` under
pytest's temporary folder.  Without Chromium or Playwright they skip.
"""

import json
import os
import re
import shutil
import threading
from pathlib import Path

import httpx
import pandas as pd
import pytest
import uvicorn
from fastapi.testclient import TestClient

from planner.cli import main
from planner.commands.serve import listening_socket
from planner.service import create_app
from planner.service.page import page_choices
from planner.service.plan_view import PlanView
from tests.conftest import EXAMPLE_NETWORK

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


# ---------------------------------------------------------------- the files

@pytest.fixture(scope="module")
def client(model):
    with TestClient(create_app(model)) as client:
        yield client


def test_page_is_served_with_its_choices(client):
    answer = client.get("/")
    assert answer.status_code == 200
    assert answer.headers["content-type"] == "text/html; charset=utf-8"
    assert answer.headers["cache-control"] == "no-cache"
    choices = re.search(r'<script id="choices" type="application/json">(.*?)</script>',
                        answer.text).group(1)
    assert json.loads(choices) == json.loads(json.dumps(page_choices()))
    assert "__VERSION__" not in answer.text and "__CHOICES__" not in answer.text
    again = client.get("/", headers={"If-None-Match": answer.headers["etag"]})
    assert again.status_code == 304 and again.content == b""


@pytest.mark.parametrize(("name", "content_type"), [
    ("app.js", "text/javascript; charset=utf-8"), ("style.css", "text/css; charset=utf-8")])
def test_static_files_have_types_and_caching(client, name, content_type):
    page = client.get("/").text
    assert re.search(rf'/static/{re.escape(name)}\?v=[0-9a-f]{{12}}"', page), name
    answer = client.get(f"/static/{name}")
    assert answer.status_code == 200
    assert answer.headers["content-type"] == content_type
    assert answer.headers["cache-control"].startswith("public, max-age=")
    assert client.get(f"/static/{name}", headers={"If-None-Match": answer.headers["etag"]}
                      ).status_code == 304
    assert client.head(f"/static/{name}").status_code == 200


def test_unknown_static_file_is_404_naming_it(client):
    answer = client.get("/static/nothing.js")
    assert answer.status_code == 404
    assert "'nothing.js'" in answer.json()["detail"]
    assert "/" not in client.get("/openapi.json").json()["paths"]


# ---------------------------------------------------------------- the browser

@pytest.fixture(scope="module")
def browser():
    if CHROMIUM is None:
        pytest.skip("no Chromium found (Debian package 'chromium'); browser tests skipped")
    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="playwright not installed; browser tests skipped")
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        yield browser
        browser.close()


@pytest.fixture(scope="module")
def artefacts(tmp_path_factory):
    """Where the screenshots go."""
    folder = os.environ.get("MAGICWEAR_ARTEFACTS")
    path = Path(folder) if folder else tmp_path_factory.mktemp("web_page_screenshots")
    path.mkdir(parents=True, exist_ok=True)
    return path


class _Service:
    """The service on a free local port, in a background thread."""

    def __init__(self, app):
        self.socket = listening_socket("127.0.0.1", 0)
        self.url = f"http://127.0.0.1:{self.socket.getsockname()[1]}"
        self.server = uvicorn.Server(uvicorn.Config(app, log_level="warning"))
        self.thread = threading.Thread(target=self.server.run,
                                       kwargs={"sockets": [self.socket]}, daemon=True)

    def __enter__(self):
        self.thread.start()
        while not self.server.started:
            if not self.thread.is_alive():
                raise RuntimeError("the service did not start")
            self.thread.join(0.05)
        return self

    def __exit__(self, *exc):
        self.server.should_exit = True
        self.thread.join(10)
        self.socket.close()


@pytest.fixture(scope="module")
def plan_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("web_page_plan")
    assert main(["plan", "--network", str(EXAMPLE_NETWORK), "--years", "5", "--out", str(out),
                 "--report"]) == 0
    return out


@pytest.fixture(scope="module")
def service(browser, model, network, plan_folder):
    with _Service(create_app(model, network, PlanView.load(plan_folder))) as running:
        yield running


@pytest.fixture(scope="module")
def curves(service):
    table = httpx.get(f"{service.url}/curves").json()
    return pd.DataFrame(table["rows"], columns=table["columns"])


@pytest.fixture
def page(browser):
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    page.set_default_timeout(10_000)
    errors = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    yield page
    page.close()
    assert not errors, errors


def count_text(page) -> str:
    return page.locator("[data-test=count]").inner_text()


def column(page, index: int) -> list[str]:
    return page.locator(f"#curves tbody tr td:nth-child({index})").all_inner_texts()


def test_network_table_filters_sorts_and_pages(service, curves, page, artefacts):
    page.goto(service.url + "/")
    page.wait_for_selector("#curves tbody tr")
    assert count_text(page) == f"{len(curves)} of {len(curves)} curve-rails"
    assert column(page, 2)[:5] == curves["curve_id"].head(5).tolist()
    assert column(page, 1)[:3] == ["1", "2", "3"]
    assert page.locator("figure.line-diagram").count() == curves["line"].nunique()
    page.screenshot(path=artefacts / "network.png", full_page=True)

    page.select_option("[data-filter=line]", "ore_line")
    page.select_option("[data-filter=rail]", "low")
    kept = curves[(curves["line"] == "ore_line") & (curves["rail"] == "low")]
    assert count_text(page) == f"{len(kept)} of {len(curves)} curve-rails"
    assert set(column(page, 3)) == {"ore_line"} and set(column(page, 5)) == {"low"}

    shown = min(len(kept), 50)
    page.click("[data-sort=radius_m]")
    radii = [float(text) for text in column(page, 6)]
    assert radii == sorted(kept["radius_m"].round(0))[:shown]
    page.click("[data-sort=radius_m]")
    radii = [float(text) for text in column(page, 6)]
    assert radii == sorted(kept["radius_m"].round(0), reverse=True)[:shown]

    page.select_option("[data-filter=line]", "")
    page.select_option("[data-filter=domain]", "false")
    out = curves[(curves["rail"] == "low") & ~curves["in_domain"]]
    assert count_text(page) == f"{len(out)} of {len(curves)} curve-rails"
    page.select_option("[data-filter=domain]", "")
    page.select_option("[data-filter=rail]", "")
    page.select_option("[data-filter=grinding]", "true")
    assert count_text(page) == f"{curves['grinding_needed'].sum()} of {len(curves)} curve-rails"
    page.select_option("[data-filter=grinding]", "")
    page.fill("input[name=text]", "metro_ring-01")
    assert count_text(page) == (f"{curves['curve_id'].str.contains('metro_ring-01').sum()} of "
                                f"{len(curves)} curve-rails")
    page.fill("input[name=text]", "")
    page.click("[data-test=next]")
    assert page.locator(".pager .range").inner_text() == f"51\u2013100 of {len(curves)}"
    page.screenshot(path=artefacts / "network_filtered.png", full_page=True)


def risk_of(service, records):
    answer = httpx.post(f"{service.url}/risk", json=records)
    assert answer.status_code == 200, answer.text
    return answer.json()


def what_if_value(page, rail_index: int, name: str) -> float:
    """A what-if number of a rail on the page, at full precision (its cell's data-value)."""
    cell = page.locator(f"#what-if-table td.what-if[data-key={name}]").nth(rail_index)
    return float(cell.get_attribute("data-value"))


def test_curve_view_and_what_if_agree_with_the_service(service, curves, page, artefacts):
    curve_id = curves["curve_id"].iloc[0]
    page.goto(f"{service.url}/#/curve/{curve_id}")
    page.wait_for_selector("#what-if-table")
    page.wait_for_selector("#curve-plan figure.chart svg path.series")
    rails = httpx.get(f"{service.url}/curves/{curve_id}").json()
    assert rails[0]["driver"] in page.locator(".driver").first.inner_text()
    page.screenshot(path=artefacts / "curve.png", full_page=True)

    high = rails[0]
    lubrication = "greased" if high["lubrication"] != "greased" else "dry"
    changes = {"lubrication": lubrication, "mgt_per_year": round(high["mgt_per_year"]) + 5.0,
               "line_speed_kmh": round(high["line_speed_kmh"]) - 10.0}
    page.select_option("#what-if select[name=lubrication]", lubrication)
    for name in ("mgt_per_year", "line_speed_kmh"):
        page.fill(f"#what-if input[name={name}]", f"{changes[name]:g}")
    page.click("[data-test=what-if-run]")
    for name, value in changes.items():
        shown = value if name == "lubrication" else f"{value:g}"
        page.wait_for_selector(f"[data-test=what-if-took]:has-text('{name} = {shown}')")
    fields = ("curve_id", "line", "km_start", "length_m", "radius_m", "cant_mm", "rail",
              "traffic", "rail_grade", "hardness_HB", "last_grinding_date",
              "last_grinding_MGT", "crack_depth_mm", "crack_length_mm", "wear_mm")
    records = [{**{name: rail[name] for name in fields if rail[name] is not None}, **changes}
               for rail in rails]
    for index, answer in enumerate(risk_of(service, records)):
        for name in ("crack_growth_mm_per_MGT", "natural_wear_mm_per_MGT",
                     "artificial_removal_mm_per_MGT", "crack_depth_in_1y_mm", "risk_mm_per_year"):
            assert what_if_value(page, index, name) == pytest.approx(answer[name], rel=1e-12)
    page.screenshot(path=artefacts / "curve_what_if.png", full_page=True)

    page.fill("#what-if input[name=cant_mm]", "500")
    page.click("[data-test=what-if-run]")
    error = page.wait_for_selector("[data-test=what-if-error]").inner_text()
    assert "HTTP 422" in error
    assert "high rail: cant_mm: 500 is out of range: must be between 0 and 200 mm" in error
    page.screenshot(path=artefacts / "curve_what_if_422.png", full_page=True)


def test_plan_view(service, plan_folder, page, artefacts):
    summary = json.loads((plan_folder / "summary.json").read_text())
    actions = pd.read_csv(plan_folder / "plan.csv")
    page.goto(f"{service.url}/#/plan")
    page.wait_for_selector("#plan-summary")
    passes = page.locator("#plan-summary tbody tr:nth-child(2) td").all_inner_texts()
    assert passes == ["Grinding passes", str(summary["plan.passes"]),
                      str(summary["baseline.passes"])]
    assert page.locator("rect.month").count() == 2 * summary["horizon_months"]
    assert page.locator("#plan-actions h3").inner_text() == f"All planned actions ({len(actions)})"
    month = int(actions["month"].mode()[0])
    page.click(f"figure.chart >> nth=0 >> rect[data-month='{month}']")
    assert page.locator("#plan-actions h3").inner_text() == (
        f"Actions of month {month} ({(actions['month'] == month).sum()})")
    report = page.get_attribute("#report-link", "href")
    answer = httpx.get(service.url + report)
    assert answer.status_code == 200 and answer.headers["content-type"].startswith("text/html")
    page.screenshot(path=artefacts / "plan.png", full_page=True)


def test_model_view(service, network, page, artefacts):
    page.goto(f"{service.url}/#/model")
    health = page.wait_for_selector("#health").inner_text()
    assert f"Curve-rails loaded\t{len(network)}" in health
    assert "NeuralSurrogate" in page.locator("#card").inner_text()
    page.screenshot(path=artefacts / "model.png", full_page=True)


def test_without_network_or_plan_the_page_says_how(browser, model, page, artefacts):
    with _Service(create_app(model)) as bare:
        page.goto(bare.url + "/")
        # The page shows "Loading the network..." first; the answer replaces it.
        page.wait_for_selector(".notice:has-text('No network is loaded')")
        assert not page.locator(".notice:has-text('Loading')").count()
        page.goto(f"{bare.url}/#/plan")
        page.wait_for_selector(".notice:has-text('magicwear plan')")
        detail = httpx.get(f"{bare.url}/plan").json()["detail"]
        assert page.locator(".notice").inner_text() == detail
        page.screenshot(path=artefacts / "plan_missing.png", full_page=True)
