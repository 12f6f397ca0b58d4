"""Drive headless Chromium to the MLflow UI's chart of ``points_mean`` and save it as a PNG.

``python docs/ui/screenshot.py TRACKING_URI EXPERIMENT SERVER OUT.png`` with an ``mlflow
server`` on that store answering at SERVER (``docs/ui/screenshot.sh`` starts one). The page is
the URL the sweep summary prints (:func:`orchestration.tracking.ui_hint`), with a search that
keeps the parent runs of cmac_model and cmac_q against Opponent(1), 1 player; the chart is
opened full screen (its own button) so the legend shows whole run names. Needs ``selenium``
(not a dependency of the project: ``pip install selenium``) and Debian's ``chromium`` and
``chromium-driver``.
"""

from __future__ import annotations

import sys
import tempfile
from urllib.parse import quote

CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--window-size=1400,1000", "--hide-scrollbars")
METRIC = "points_mean"
RUNS = "tags.kind = 'config' and tags.learner LIKE 'cmac%' and tags.opponent_pr = '1' and tags.team_size = '1'"


def chart_url(tracking_uri: str, experiment: str, server: str) -> str:
    """The summary's runs-view URL of ``experiment``, searching for :data:`RUNS`."""
    from orchestration.tracking import open_client, ui_hint

    exp = open_client(tracking_uri).get_experiment_by_name(experiment)
    if exp is None:
        raise SystemExit(f"mlflow.experiment: {experiment!r} does not exist in {tracking_uri}")
    _, url = ui_hint(tracking_uri, exp.experiment_id, server)
    return f"{url}&searchFilter={quote(RUNS)}"


def shoot(url: str, out: str, timeout_s: float = 120.0) -> None:
    """Open ``url``, wait for the :data:`METRIC` chart, open it full screen, save it to ``out``."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support import expected_conditions as ec
    from selenium.webdriver.support.ui import WebDriverWait

    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    with tempfile.TemporaryDirectory() as profile:  # a new empty profile: nothing remembered
        for flag in (*CHROMIUM_FLAGS, f"--user-data-dir={profile}"):
            opts.add_argument(flag)
        driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
        try:
            wait = WebDriverWait(driver, timeout_s)
            driver.get(url)
            card = f"//div[@data-testid='experiment-view-compare-runs-card'][.//h4[@title='{METRIC}']]"
            wait.until(ec.presence_of_element_located((By.XPATH, f"{card}//*[contains(@class, 'scatterlayer')]")))
            driver.find_element(By.XPATH, f"{card}//button[@data-component-id='fullscreen_button_chartcard']").click()
            modal = wait.until(ec.visibility_of_element_located(
                (By.XPATH, "//div[@role='dialog']//div[contains(@class, 'modal-content')]"
                           "[.//*[contains(@class, 'scatterlayer')]]")))
            wait.until(lambda d: modal.find_elements(By.CSS_SELECTOR, ".scatterlayer .trace"))
            driver.execute_script("return new Promise(r => setTimeout(r, 1500))")  # (plotly's transition)
            modal.screenshot(out)
        finally:
            driver.quit()


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit("usage: python docs/ui/screenshot.py TRACKING_URI EXPERIMENT SERVER OUT.png")
    uri, experiment, server, out = sys.argv[1:]
    page = chart_url(uri, experiment, server)
    print(f"screenshot of {page}")
    shoot(page, out)
