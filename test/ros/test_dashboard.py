"""
The browser dashboard, in a real browser: headless Chromium against a running node.

The simulator node drives the stability node (the ES2 of the modified design,
``handlebar.inertia_scale`` = 0.1, self-stable at 6 m/s, not at 3 m/s), the
``dashboard`` subcommand serves the page, and Selenium drives Debian's ``chromium``
with its ``chromedriver``. The test reads the page's own bokeh models in the browser
(``Bokeh.documents[0]``: the verdict, the speed marker, the update counter), so what
it checks is what the browser shows:

* the page shows the node's current verdict (the node's ``~/is_stable``, read by a test
  client), before and after a speed change;
* the speed marker follows the simulated speed: after a ``cmd_vel`` from 6 to 3 m/s it
  is below 5 m/s within 1 s of the odometry;
* the page updates at 10 Hz or more;
* the server listens on 127.0.0.1 only (its sockets, read with psutil);
* a screenshot is saved under the test's temporary folder.

Without chromium and chromedriver the test skips, saying so; under CI (``CI`` set,
where ``.ci/run`` installs them) their absence is a failure.
"""

import os
import re
import shutil
import signal
import subprocess
import sys
import time

from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
import pytest
from support.stability_client import StabilityClient, start_node

from .test_simulator_node import simulator_executable

VEHICLE = ['-p', 'handlebar.inertia_scale:=0.1']
PAGE = ('const doc = Bokeh.documents[0];'
        'const get = (name) => doc.get_model_by_name(name);'
        "return [get('verdict').text, get('speed_marker').data.x[0],"
        " Number(get('frames').text)];")


def browser_tools():
    """Return (chromium, chromedriver) paths, or skip (fail under CI) without them."""
    chromium = shutil.which('chromium') or shutil.which('chromium-browser')
    driver = shutil.which('chromedriver')
    if chromium and driver:
        return chromium, driver
    reason = ('headless Chromium is not installed (Debian packages chromium and '
              'chromium-driver; .ci/run installs them)')
    if os.environ.get('CI'):
        pytest.fail(reason)
    pytest.skip(reason)


def dashboard_url(log, process, timeout=60):
    """Return the address the dashboard printed (``dashboard: URL``)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = re.search(r'^dashboard: (http://\S+)$', log.read_text(), re.M)
        if found:
            return found.group(1)
        assert process.poll() is None, log.read_text()
        time.sleep(0.1)
    raise AssertionError('no dashboard address within %d s:\n%s' % (timeout, log.read_text()))


@pytest.mark.slow
def test_the_dashboard_tracks_the_node_in_chromium(tmp_path, start_process):
    chromium, driver_path = browser_tools()
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    import psutil

    sim = start_process([simulator_executable(), '--ros-args', *VEHICLE,
                         '-p', 'initial_speed:=6.0'],
                        stdout=open(tmp_path / 'simulator.log', 'w'),
                        stderr=subprocess.STDOUT)
    node = start_node(start_process, tmp_path / 'stability.log', *VEHICLE,
                      '-p', 'speed.topic:=odom', '-p', 'speed.message_type:=Odometry')
    log = tmp_path / 'dashboard.log'
    dash = start_process([sys.executable, '-m', 'escooter_stability.cli', 'dashboard',
                          '--port', '0'], stdout=open(log, 'w'), stderr=subprocess.STDOUT)
    client = StabilityClient()
    odom = []
    client.node.create_subscription(Odometry, '/odom',
                                    lambda m: odom.append(m.twist.twist.linear.x), 100)
    cmd_vel = client.node.create_publisher(Twist, '/cmd_vel', 10)
    options = Options()
    for argument in ('--headless=new', '--no-sandbox', '--disable-gpu',
                     '--disable-dev-shm-usage', '--window-size=1200,900'):
        options.add_argument(argument)
    options.binary_location = chromium
    browser = None
    try:
        url = dashboard_url(log, dash)
        assert url.startswith('http://127.0.0.1:')
        listening = [c.laddr for c in psutil.Process(dash.pid).net_connections('inet')
                     if c.status == psutil.CONN_LISTEN]
        assert listening and all(a.ip in ('127.0.0.1', '::1') for a in listening), listening
        client.wait_until(lambda: client.latest('is_stable') is not None
                          and client.latest('is_stable').data is True, 60,
                          'the node self-stable at 6 m/s')
        browser = webdriver.Chrome(service=Service(driver_path), options=options)
        browser.get(url)

        errors = []

        def page():
            try:
                return browser.execute_script(PAGE)
            except Exception as e:  # the page's bokeh document is not there yet
                errors.append(str(e).splitlines()[0])
                return None

        def state_now():
            state = page()
            assert state is not None, errors[-1]
            return state

        # The first page of a bokeh server on a loaded 2-core machine may take a minute
        # (its session, the document's JS); the tracking below is timed separately.
        deadline = time.monotonic() + 120
        while True:
            state = page()
            if state and state[0] == 'self-stable at the measured speed' and state[1]:
                break
            assert time.monotonic() < deadline, 'page state: %r, last errors: %r' % (
                state, errors[-3:])
            time.sleep(0.1)
        assert abs(state[1] - 6.0) < 0.1
        # Updates at 10 Hz or more (it is set to 20 Hz).
        first, t0 = state_now()[2], time.monotonic()
        time.sleep(2.0)
        rate = (state_now()[2] - first) / (time.monotonic() - t0)
        assert rate >= 10.0, rate
        # A speed change: the marker follows the odometry within 1 s.
        command = Twist()
        command.linear.x = 3.0
        cmd_vel.publish(command)
        seen_odom = seen_page = None
        deadline = time.monotonic() + 30
        published = time.monotonic()
        while seen_page is None:
            now = time.monotonic()
            assert now < deadline, 'the speed never went below 5 m/s on the page'
            if seen_odom is None and odom and odom[-1] < 5.0:
                seen_odom = now
            state = page()
            if state and state[1] is not None and state[1] < 5.0:
                seen_page = now
                seen_odom = now if seen_odom is None else seen_odom  # the page was first
            if seen_odom is None and now - published > 0.5:  # until it is heard
                cmd_vel.publish(command)
                published = now
            time.sleep(0.05)
        assert seen_page - seen_odom <= 1.0, seen_page - seen_odom
        client.wait_until(lambda: client.latest('is_stable').data is False, 30,
                          'the node not self-stable at 3 m/s')
        deadline = time.monotonic() + 5
        while not state_now()[0].startswith('not self-stable'):
            assert time.monotonic() < deadline, state_now()
            time.sleep(0.1)
        browser.save_screenshot(str(tmp_path / 'dashboard.png'))
        assert (tmp_path / 'dashboard.png').read_bytes()[:4] == b'\x89PNG'
    finally:
        if browser is not None:
            browser.quit()
        client.close()
    for process in (dash, node, sim):
        process.send_signal(signal.SIGINT)
    for process in (dash, node, sim):
        assert process.wait(timeout=30) == 0
    assert 'Traceback' not in log.read_text(), log.read_text()
