"""The 3-D viewer in a real browser: headless Chromium (Debian's `chromium` and
`chromium-driver`, installed by .ci/run) over pages generated from short runs
by `examples/record.rs` and `examples/view/`. Screenshots go to out/viewer/.

Checks: the page loads with no console errors; the canvas is not blank;
moving the time slider changes the picture and the displayed time; a tether's
colour differs between a taut and a slack frame, both in what the page says
and in the rendered pixels; the recording the page shows is the file's."""
import io
import os
import pathlib
import re
import shutil
import subprocess
import tempfile

import numpy as np
import pytest

import recording_format

REPO = pathlib.Path(__file__).resolve().parents[2]
OUT = REPO / "out" / "viewer"
SLACK_RGB = (160, 160, 160)  # the page's colour of a zero-tension element

webdriver = pytest.importorskip("selenium.webdriver")
from PIL import Image  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402
from selenium.webdriver.support.ui import Select, WebDriverWait  # noqa: E402

# Long runs (builds, a browser): left out of the quick tier (tests/run_all.sh --quick).
pytestmark = pytest.mark.slow


def need(tool: str) -> str:
    """Path of `tool`; a CI run fails without it, a developer's run skips."""
    path = shutil.which(tool)
    if path is None:
        if os.environ.get("CI"):
            pytest.fail(f"{tool} is not installed (.ci/run installs it)")
        pytest.skip(f"{tool} is not installed (apt-get install chromium chromium-driver npm)")
    return path


def cargo_example(*args: str) -> str:
    out = subprocess.run(["cargo", "run", "--release", "--quiet", "--example", *args],
                         cwd=REPO, check=True, capture_output=True, text=True)
    return out.stdout


def make_page(name: str, record_args: list[str]) -> tuple[pathlib.Path, dict]:
    """Records a run, reads the file with the independent reader, and builds its page."""
    OUT.mkdir(parents=True, exist_ok=True)
    rec = OUT / f"{name}.rec"
    page = OUT / f"{name}.html"
    cargo_example("record", "--", *record_args, "-o", str(rec))
    cargo_example("view", "--", str(rec), "-o", str(page))
    return page, recording_format.read(rec)


@pytest.fixture(scope="module")
def browser():
    chromium, chromedriver = need("chromium"), need("chromedriver")
    need("npm")  # the page generator fetches three.js with it on first use
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    profile = tempfile.mkdtemp(prefix="viewer-chromium-")
    for flag in ["--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--no-first-run", f"--user-data-dir={profile}", "--window-size=1280,800",
                 "--force-device-scale-factor=1"]:
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=opts, service=webdriver.ChromeService(executable_path=chromedriver))
    # The window's size is not the page's: fix the viewport itself.
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {"width": 1280, "height": 800, "deviceScaleFactor": 1, "mobile": False})
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture(scope="module")
def payout(browser):
    """Winch 1 pays out 40 m between 1 and 2 s in still air: tether 1 goes slack. 3 s."""
    page, rec = make_page("payout", ["--scenario", "payout", "--t-end", "3"])
    load(browser, page, "#paused")
    return browser, rec


def load(driver, page: pathlib.Path, fragment: str = ""):
    driver.get_log("browser")  # drop what came before
    driver.get(page.as_uri() + fragment)
    WebDriverWait(driver, 60).until(lambda d: d.execute_script("return !!(window.viewer && window.viewer.ready)"))


def screenshot(driver, name: str) -> np.ndarray:
    png = driver.get_screenshot_as_png()
    (OUT / f"{name}.png").write_bytes(png)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def canvas_box(driver):
    r = driver.execute_script("const r = document.querySelector('#scene canvas').getBoundingClientRect(); return [r.left, r.top, r.width, r.height];")
    return [int(round(v)) for v in r]


def shown_time(driver) -> float:
    text = driver.find_element(By.ID, "time").text
    m = re.fullmatch(r"t = (-?\d+\.\d+) s", text)
    assert m, f"time display reads {text!r}"
    return float(m.group(1))


def test_loads_without_console_errors_and_draws(payout):
    driver, rec = payout
    errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == [], errors
    # The page parsed the same recording the independent reader did.
    assert driver.execute_script("return viewer.frames") == len(rec["t"])
    np.testing.assert_array_equal(driver.execute_script("return viewer.times()"), rec["t"])
    # Opened with #paused: at 0.1× (the software renderer is slow, and the
    # run is 3 s) the button plays, time goes on, and it pauses.
    Select(driver.find_element(By.ID, "speed")).select_by_value("0.1")
    play = driver.find_element(By.ID, "play")
    assert driver.execute_script("return viewer.playing()") is False and play.text == "Play"
    play.click()
    assert driver.execute_script("return viewer.playing()") is True and play.text == "Pause"
    WebDriverWait(driver, 30).until(lambda d: d.execute_script("return viewer.frame()") > 0)
    play.click()
    assert driver.execute_script("return viewer.playing()") is False and play.text == "Play"
    k = driver.execute_script("return viewer.frame()")
    assert 0 < k < len(rec["t"]) - 1
    img = screenshot(driver, "payout_loaded")
    x, y, w, h = canvas_box(driver)
    assert (w, h) == (1280, 800)
    # Not blank: the middle of the scene (between the panels) holds many
    # colours and much that is not the background.
    mid = img[200:560, 300:900]
    background = np.array([27, 34, 48])
    differs = np.abs(mid - background).sum(axis=2) > 30
    assert differs.mean() > 0.2, f"only {differs.mean():.1%} of the scene differs from the background"
    assert len(np.unique(mid.reshape(-1, 3), axis=0)) > 100


def test_time_slider_moves_the_picture_and_the_time(payout):
    driver, rec = payout
    slider = driver.find_element(By.ID, "slider")
    slider.click()
    slider.send_keys(Keys.HOME)
    assert driver.execute_script("return viewer.frame()") == 0
    assert shown_time(driver) == pytest.approx(rec["t"][0], abs=0.005)
    before = screenshot(driver, "payout_slider_start")
    slider.send_keys(Keys.END)
    last = len(rec["t"]) - 1
    assert driver.execute_script("return viewer.frame()") == last
    assert int(slider.get_attribute("value")) == last
    assert shown_time(driver) == pytest.approx(rec["t"][-1], abs=0.005)
    after = screenshot(driver, "payout_slider_end")
    changed = (np.abs(after - before).sum(axis=2) > 30).sum()
    assert changed > 2000, f"only {changed} pixels changed between the first and the last frame"
    # Dragging the slider's thumb to the middle lands on a time in between.
    slider.send_keys(Keys.HOME)
    width = slider.size["width"]
    webdriver.ActionChains(driver).click(slider).perform()  # at the element's centre
    k = driver.execute_script("return viewer.frame()")
    assert 0.3 * last < k < 0.7 * last, f"clicking the slider's middle ({width} px wide) went to frame {k}"
    assert shown_time(driver) == pytest.approx(rec["t"][k], abs=0.005)


def visible_pixel(driver, cable: int, element: int):
    """Page pixel of an element's midpoint, or None when a panel covers it or it is off screen."""
    x, y = driver.execute_script(f"return viewer.elementPixel({cable}, {element})")
    on_canvas = driver.execute_script(
        "const e = document.elementFromPoint(arguments[0], arguments[1]); return !!e && e.tagName === 'CANVAS';", x, y)
    return (int(round(x)), int(round(y))) if on_canvas else None


def nearest(img: np.ndarray, xy, rgb) -> float:
    """Smallest colour distance to `rgb` in the 3×3 pixels about `xy`."""
    x, y = xy
    patch = img[y - 1:y + 2, x - 1:x + 2].reshape(-1, 3)
    return float(np.abs(patch - np.array(rgb)).sum(axis=1).min())


def test_tether_colour_changes_between_taut_and_slack(payout):
    driver, rec = payout
    t, ten = rec["t"], rec["tensions"]
    n1 = len(rec["cables"][0]["elements"])
    assert rec["cables"][0]["kind"] == "tether" and rec["cables"][0]["number"] == 0
    taut = int(np.searchsorted(t, 0.5))
    assert (ten[taut, :n1] > 1000).all(), "tether 1 is taut before the payout"
    # Slack frames: the last second, where elements of tether 1 carry nothing.
    candidates = [(k, e) for k in range(int(np.searchsorted(t, 2.0)), len(t)) for e in range(1, n1 - 1) if ten[k, e] == 0.0]
    assert candidates, "tether 1 never goes slack in the payout run"
    checked = 0
    for k, e in candidates[::7]:
        driver.execute_script(f"viewer.setFrame({taut})")
        xy_taut = visible_pixel(driver, 0, e)
        img_taut = screenshot(driver, "payout_taut")
        driver.execute_script(f"viewer.setFrame({k})")
        xy_slack = visible_pixel(driver, 0, e)
        if xy_taut is None or xy_slack is None:
            continue
        img_slack = screenshot(driver, "payout_slack")
        c_taut = driver.execute_script(f"return viewer.tetherColor({taut}, 0, {e})")
        c_slack = driver.execute_script(f"return viewer.tetherColor({k}, 0, {e})")
        # What the page says: grey when slack, a colour-map colour when taut.
        assert tuple(c_slack) == SLACK_RGB
        assert np.abs(np.array(c_taut) - SLACK_RGB).sum() > 100, c_taut
        # What it draws: those colours at the element, and they differ.
        assert nearest(img_taut, xy_taut, c_taut) <= 12, (xy_taut, c_taut, img_taut[xy_taut[1], xy_taut[0]])
        assert nearest(img_slack, xy_slack, c_slack) <= 12, (xy_slack, c_slack, img_slack[xy_slack[1], xy_slack[0]])
        assert nearest(img_slack, xy_slack, c_taut) > 60
        checked += 1
        if checked == 3:
            break
    assert checked >= 1, "no slack element of tether 1 was visible on the canvas"


@pytest.mark.slow
def test_scenario_a_at_the_gust_peak_and_a_storm_with_a_tether_on_the_ground(browser):
    """The README's pictures: scenario A at its peak focal-plane error, and the
    25 m/s storm once tether 1 lies on the ground; both pages load cleanly."""
    for name, args, pick in [
        ("scenario_a", ["--scenario", "a", "--t-end", "20"], lambda r: int(np.argmax(r["focal_plane"]))),
        ("storm", ["--scenario", "storm", "--t-end", "16"], lambda r: len(r["t"]) - 1),
    ]:
        page, rec = make_page(name, args)
        load(browser, page, "#paused")
        k = pick(rec)
        browser.execute_script(f"viewer.setFrame({k})")
        assert shown_time(browser) == pytest.approx(rec["t"][k], abs=0.005)
        screenshot(browser, f"{name}_frame")
        errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
        assert errors == [], errors
    # With the ground and the winch limits (defaults), tether 1 is not left slack in the
    # storm: its winch holds the minimum tension, and the rope sags onto the ground.
    n1 = len(rec["cables"][0]["elements"])
    nodes1 = sorted({i for e in rec["cables"][0]["elements"] for i in e} - {b["node"] for b in rec["bodies"]})
    z1 = rec["positions"][-1, nodes1, 2]
    assert np.abs(z1).min() < 0.05 and z1.min() > -0.05, f"tether 1's nodes at the end: z = {z1}"
    assert (rec["tensions"][-1, :n1] > 0).all(), "the storm's tether 1 should be held taut by its winch"
