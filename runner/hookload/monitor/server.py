"""The monitor's web page: a Starlette application served by uvicorn, the page's state pushed
to the browser as server-sent events (sse-starlette) whenever it changes, and every script
served from installed packages (plotly.js from the ``plotly`` package), so that the page works
with no network beyond the rig's own machine."""
from __future__ import annotations

import asyncio
import json
import threading
from importlib import resources
from pathlib import Path

PAGE_FILES = {"/": ("index.html", "text/html"), "/monitor.js": ("monitor.js", "text/javascript"),
              "/monitor.css": ("monitor.css", "text/css")}
PUSH_EVERY_S = 0.05   # how often a page's stream looks for a newer state (a comparison of two numbers)


class Board:
    """The state the page shows, replaced whole by the monitor's thread after every look."""

    def __init__(self):
        self._lock = threading.Lock()
        self.version = 0
        self.text = json.dumps({"status": "starting"})

    def publish(self, state: dict) -> None:
        with self._lock:
            self.version += 1
            self.text = json.dumps({**state, "version": self.version}, allow_nan=False, default=str)

    def read(self) -> tuple[int, str]:
        with self._lock:
            return self.version, self.text


def plotly_script() -> Path:
    """plotly.js as the installed ``plotly`` package ships it."""
    import plotly

    return Path(plotly.__file__).resolve().parent / "package_data" / "plotly.min.js"


def application(board: Board, stopping=lambda: False):
    """The Starlette application of the page (``/``, its script and style, ``/state`` as JSON,
    ``/stream`` as server-sent events, which end when ``stopping()`` is true)."""
    from sse_starlette.sse import EventSourceResponse
    from starlette.applications import Starlette
    from starlette.responses import FileResponse, Response
    from starlette.routing import Route

    page = resources.files("hookload.monitor") / "page"

    def static(name: str, media: str):
        async def endpoint(request):
            return Response((page / name).read_text(encoding="utf-8"), media_type=media,
                            headers={"Cache-Control": "no-store"})
        return endpoint

    async def plotly_js(request):
        return FileResponse(plotly_script(), media_type="text/javascript")

    async def state(request):
        return Response(board.read()[1], media_type="application/json", headers={"Cache-Control": "no-store"})

    async def stream(request):
        async def states():
            seen = -1
            while not stopping():
                version, text = board.read()
                if version != seen:
                    seen = version
                    yield {"event": "state", "data": text}
                await asyncio.sleep(PUSH_EVERY_S)
        return EventSourceResponse(states(), ping=15)

    routes = [Route(path, static(name, media)) for path, (name, media) in PAGE_FILES.items()]
    routes += [Route("/plotly.min.js", plotly_js), Route("/state", state), Route("/stream", stream)]
    return Starlette(routes=routes)


def server(board: Board, host: str, port: int):
    """A uvicorn server of the page, to be run with ``.run()`` (``.should_exit`` stops it, and
    ends the pages' streams, from any thread)."""
    import uvicorn

    served: list[uvicorn.Server] = []
    config = uvicorn.Config(application(board, lambda: served[0].should_exit), host=host, port=port,
                            log_level="warning", access_log=False, lifespan="off")
    served.append(uvicorn.Server(config))
    return served[0]
