#!/usr/bin/env python3
"""A whole emulator session driven from the operator's page in a real browser (Debian's chromium and
chromedriver through Selenium): start, block I's solution shown at the turn step, "camera turned,
continue", abort during block II, resume from the sessions list, completion with the solution of
both blocks. Screenshots of each step go to --screens (docs/img/page-running.png in the README comes
from here). Exit 0 passed, 1 failed, 77 skipped (no browser, no multicast on loopback).

    browser_test.py --cibd build/ci/host/cli/cibd --emulator build/ci/firmware/ports/host/cibfw-sim
"""
import argparse
import os
import shutil
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import station_harness as h  # noqa: E402

# Headless flags that work on these machines (a fresh profile, no background networking).
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--window-size=430,2000"]


def browser(profile):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    o = webdriver.ChromeOptions()
    o.binary_location = "/usr/bin/chromium"
    for f in FLAGS + ["--user-data-dir=" + profile]:
        o.add_argument(f)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cibd", required=True)
    ap.add_argument("--emulator", required=True)
    ap.add_argument("--screens", default=os.environ.get("CIB_SCREENS", "web-screens"))
    args = ap.parse_args()
    try:
        import selenium  # noqa: F401
    except ImportError:
        print("SKIPPED: no selenium (Debian python3-selenium)")
        return h.SKIP
    if not (shutil.which("chromium") and shutil.which("chromedriver")):
        print("SKIPPED: no chromium / chromedriver (Debian chromium, chromium-driver)")
        return h.SKIP
    if not h.multicast_loops_back():
        print("SKIPPED: LCM multicast does not loop back: ip route add 224.0.0.0/4 dev lo")
        return h.SKIP
    os.makedirs(args.screens, exist_ok=True)
    st = h.Station(args.cibd, args.emulator)
    d = browser(os.path.join(st.dir, "profile"))
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    def shot(name):
        d.save_screenshot(os.path.join(args.screens, name + ".png"))

    def wait(cond, seconds, what):
        try:
            WebDriverWait(d, seconds, poll_frequency=0.2).until(lambda _: cond())
        except Exception:
            shot("failed")
            raise AssertionError(f"not within {seconds} s: {what}; page phase "
                                 f"{d.execute_script('return window.cib.session && window.cib.session.phase')}; "
                                 f"cibd: {st.output()[-2000:]}")

    phase = lambda: d.execute_script("return window.cib.session && window.cib.session.phase")  # noqa: E731
    click = lambda css: d.find_element(By.CSS_SELECTOR, css).click()  # noqa: E731
    try:
        d.get(st.base + "/")
        wait(lambda: d.find_element(By.ID, "conn").text == "live", 20, "the live stream")
        shot("1-idle")
        click('button[data-cmd="start"]')
        wait(lambda: phase() == "block", 60, "block I running")
        wait(lambda: d.execute_script("return window.cib.session.stops_done") >= 3, 60, "three stops of block I")
        shot("2-running")
        # Block I is adjusted before the turn step: its solution is on the page.
        wait(lambda: phase() == "turn", 120, "the turn step")
        assert d.find_element(By.ID, "turn").is_displayed(), "the turn step is shown"
        wait(lambda: d.find_elements(By.CSS_SELECTOR, '.solution[data-blocks="I"]'), 30, "block I's solution")
        sol = d.find_element(By.CSS_SELECTOR, '.solution[data-blocks="I"]').text
        assert "σ̂0" in sol and "worst point σ" in sol, sol
        wait(lambda: d.find_elements(By.CSS_SELECTOR, '.solution[data-blocks="I"] .sigma canvas'), 20, "its chart")
        shot("3-turn-step-block-I-solution")
        click('button[data-cmd="turned"]')
        wait(lambda: phase() == "block" and d.execute_script("return window.cib.session.block") == 1, 30, "block II")
        wait(lambda: d.execute_script("return window.cib.session.stops_done") >= 2, 60, "two stops of block II")
        shot("4-block-II")
        click('#run-controls button[data-cmd="abort"]')
        wait(lambda: phase() in ("aborted", "ended"), 60, "the abort")
        session_id = d.execute_script("return window.cib.session.session").split("/")[-1]
        wait(lambda: d.find_elements(By.CSS_SELECTOR, f'button[data-session="{session_id}"]'), 20, "a resume button")
        shot("5-aborted")
        click(f'button[data-session="{session_id}"]')
        wait(lambda: phase() == "ended" and "exit 0" in d.execute_script("return window.cib.session.message"), 180,
             "the resumed session's completion")
        wait(lambda: d.find_elements(By.CSS_SELECTOR, '.solution[data-blocks="I+II"]'), 30, "the solution of I+II")
        shot("6-complete")
        lat = d.execute_script("return window.cib.latenciesMs")
        if lat:
            print(f"page update after a trigger: median {statistics.median(lat):.1f} ms, max {max(lat):.1f} ms "
                  f"over {len(lat)} triggers (one browser)")
        print("browser test passed; screenshots in", args.screens)
        return 0
    finally:
        d.quit()
        st.stop()
        shutil.rmtree(st.dir, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
