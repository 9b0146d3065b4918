"""Check ``pendant --web`` in headless Chromium: the page loads and a key press jogs.

Starts a cabinet (``controller serve``), serves the pendant with ``pendant --web --connect`` to
it, opens the page in headless Chromium over the DevTools protocol, presses F10 (servo), F9
(enabling) and Q (jog J1 plus) as keyboard events in the page, and reads joint 1 from a second,
observing session on the cabinet before and after. Prints one JSON object; screenshots go to
``--out``. Not collected by pytest (it needs a Chromium: ``apt-get install chromium``).

    .venv/bin/python tests/pendant/web_check.py --out /tmp/web-check
"""

from __future__ import annotations

import argparse
import asyncio
import base64
import json
import subprocess
import sys
import time
from pathlib import Path

import aiohttp

from pendant.processes import Cabinet, attach, free_port

KEYS = {"F9": ("F9", 120), "F10": ("F10", 121), "q": ("KeyQ", 81)}


async def run(url: str, out: Path, devtools_port: int) -> list[str]:
    chrome = subprocess.Popen(
        ["chromium", "--headless", "--no-sandbox", "--disable-gpu", f"--remote-debugging-port={devtools_port}", "--window-size=1400,900", "about:blank"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    shots = []
    try:
        async with aiohttp.ClientSession() as http:
            for _ in range(100):
                try:
                    pages = await (await http.get(f"http://127.0.0.1:{devtools_port}/json")).json()
                    break
                except aiohttp.ClientError:
                    await asyncio.sleep(0.1)
            ws_url = next(p for p in pages if p["type"] == "page")["webSocketDebuggerUrl"]
            async with http.ws_connect(ws_url, max_msg_size=0) as ws:
                counter = 0

                async def cdp(method: str, **params):
                    nonlocal counter
                    counter += 1
                    mine = counter
                    await ws.send_json({"id": mine, "method": method, "params": params})
                    while True:
                        msg = await ws.receive_json()
                        if msg.get("id") == mine:
                            return msg.get("result", msg)

                async def shot(name: str) -> None:
                    data = await cdp("Page.captureScreenshot", format="png")
                    path = out / f"{name}.png"
                    path.write_bytes(base64.b64decode(data["data"]))
                    shots.append(str(path))

                async def key(k: str) -> None:
                    code, vk = KEYS[k]
                    base = {"key": k, "code": code, "windowsVirtualKeyCode": vk}
                    if len(k) == 1:
                        await cdp("Input.dispatchKeyEvent", type="keyDown", text=k, **base)
                    else:
                        await cdp("Input.dispatchKeyEvent", type="rawKeyDown", **base)
                    await cdp("Input.dispatchKeyEvent", type="keyUp", **base)

                await cdp("Page.enable")
                await cdp("Page.navigate", url=url)
                await asyncio.sleep(10)  # the page starts the pendant process and connects
                await shot("web_loaded")
                await cdp("Runtime.evaluate", expression="(document.querySelector('.xterm-helper-textarea')||document.body).focus()")
                await key("F10")
                await asyncio.sleep(1.5)
                await key("F9")
                await asyncio.sleep(1.0)
                for _ in range(12):  # a held key, repeating at 25 Hz
                    await key("q")
                    await asyncio.sleep(0.04)
                await asyncio.sleep(1.5)
                await shot("web_jogged")
    finally:
        chrome.terminate()
        chrome.wait()
    return shots


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("/tmp/pendant-web-check"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    cabinet = Cabinet()
    cabinet.wait_ready()
    web_port = free_port()
    web = subprocess.Popen(
        [sys.executable, "-m", "pendant", "--web", "--web-port", str(web_port), "--connect", f"{cabinet.host}:{cabinet.port}"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    try:
        observer = attach(cabinet.host, cabinet.port)
        before = observer.command("get_state").data["joints"][0]
        time.sleep(2.0)  # textual-serve starting up: there is no readiness signal to wait on
        shots = asyncio.run(run(f"http://localhost:{web_port}", args.out, free_port()))
        after = observer.command("get_state").data["joints"][0]
        observer.close()
    finally:
        web.terminate()
        web.wait()
        cabinet.shutdown()
    print(json.dumps({"page_loaded": bool(shots), "j1_before_deg": before, "j1_after_deg": after, "key_press_jogged": abs(after - before) > 0.1, "screenshots": shots}))


if __name__ == "__main__":
    main()
