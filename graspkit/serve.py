"""A model server for an export: `graspkit serve EXPORT [--host 127.0.0.1 --port 8000]`, on
LitServe (Lightning's serving library).

    GET  /health    "ok" once the model is loaded
    GET  /info      task, model, labels, inputs and versions (model.json's)
    POST /predict   the task's input; the response is what `predict.py --json` prints:
                    text:    JSON {"text": "..."} or {"object": "iron", "sense": "iron.n.04"}
                    images:  multipart form, field "image" (PNG/JPEG; scene also an RGB-D .npz),
                             optional field "camera" (the camera JSON, scene and grasp2d tasks);
                             grasp2d also "depth" (.npy metres / 16-bit .png mm) and "top_k"
                    shape3d: multipart form, field "rgbd" (.npz), "mesh" (.ply/.obj/.stl) or
                             "points" (.ply/.pcd/.xyz)
                    grasp6d: multipart form, field "depth" (.npz with depth, K, T_world_camera;
                             or .npy / .png with the field "camera")

A malformed request (wrong content type, empty or oversized body, bad JSON, a truncated image,
an input the export's task does not take) gets a 4xx with a one-line `detail`; the server
stays up. Requests are not batched: each prediction takes milliseconds, and LitServe's batched
loop fails every request of a batch when one of them is bad.
"""


import json
import logging
import os
import tempfile
from pathlib import Path

from graspkit.errors import GraspkitError

JSON_KINDS = ("text", "object")
FILE_SUFFIXES = {"image": (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".npz"), "rgbd": (".npz",),
                 "mesh": (".ply", ".obj", ".stl", ".off"), "points": (".ply", ".pcd", ".xyz", ".xyzn", ".pts"),
                 "depth": (".npz", ".npy", ".png")}
CONTENT_SUFFIX = {"image/png": ".png", "image/jpeg": ".jpg", "application/x-npz": ".npz"}


class RequestGuard:
    """ASGI middleware in front of POST /predict: content type, size, empty body and JSON syntax
    are checked before a request reaches the model (4xx, one line); the body is then replayed."""

    def __init__(self, app, max_bytes: int, path: str = "/predict"):
        self.app, self.max_bytes, self.path = app, int(max_bytes), path

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or scope["path"] != self.path or scope["method"] != "POST":
            return await self.app(scope, receive, send)
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}
        ctype = headers.get("content-type", "")
        is_json, is_form = ctype.startswith("application/json"), ctype.startswith("multipart/form-data")
        if not (is_json or is_form):
            return await _reply(send, 415, f"content type must be application/json or multipart/form-data, not {ctype or 'none'!r}")
        body, more, size = b"", True, 0
        while more:  # an oversized body is read to its end (not kept), so the client gets the 413
            message = await receive()
            if message["type"] == "http.disconnect":
                return None
            chunk = message.get("body", b"")
            size += len(chunk)
            if size <= self.max_bytes:
                body += chunk
            more = message.get("more_body", False)
        if size > self.max_bytes:
            return await _reply(send, 413, f"request body of {size} bytes is over the limit of {self.max_bytes}")
        if not body:
            return await _reply(send, 400, "empty request body")
        if is_json:
            try:
                payload = json.loads(body)
            except (UnicodeDecodeError, json.JSONDecodeError) as exc:
                return await _reply(send, 400, f"request body is not valid JSON ({exc.msg if hasattr(exc, 'msg') else exc})")
            if not isinstance(payload, dict):
                return await _reply(send, 400, "request JSON must be an object, e.g. {\"text\": \"...\"}")
        sent = False
        if is_form:  # parse it once here so that a malformed form is a 400, not a worker error
            from starlette.requests import Request as StarletteRequest

            async def once():
                return {"type": "http.request", "body": body, "more_body": False}

            try:
                form = await StarletteRequest(scope, once).form()
                await form.close()
            except Exception as exc:
                return await _reply(send, 400, f"malformed multipart form ({type(exc).__name__})")

        async def replay():
            nonlocal sent
            if sent:
                return await receive()
            sent = True
            return {"type": "http.request", "body": body, "more_body": False}

        return await self.app(scope, replay, send)


async def _reply(send, status: int, detail: str):
    body = json.dumps({"detail": detail}).encode()
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]})
    await send({"type": "http.response.body", "body": body})


import litserve as ls  # noqa: E402  (this module is imported only to serve)
from fastapi import HTTPException, Request  # noqa: E402


class _ShutdownRace(logging.Filter):
    """Drops LitServe's "Monitoring worker crashed" traceback when its worker monitor finds the
    process manager already gone (a broken pipe at Ctrl-C or SIGTERM): a clean stop, not a crash."""

    def filter(self, record: logging.LogRecord) -> bool:
        gone = (BrokenPipeError, ConnectionError, EOFError)
        return not (record.exc_info and isinstance(record.exc_info[1], gone) and "Monitoring" in record.getMessage())


logging.getLogger("litserve.server").addFilter(_ShutdownRace())


class GraspkitAPI(ls.LitAPI):
    def __init__(self, export_dir: str):
        super().__init__()
        self.export_dir = export_dir

    def setup(self, device):
        from graspkit.api import load_export
        from graspkit.export import read_meta
        from graspkit.registry import get

        self.meta = read_meta(self.export_dir)
        self.inputs = get(self.meta["task"]).inputs
        self.options = get(self.meta["task"]).options
        self.predictor = load_export(self.export_dir)

    def decode_request(self, request: Request):
        """-> (kind, value, options, temporary file or None)."""
        if any(k in request for k in JSON_KINDS) or not hasattr(request, "getlist"):
            return self._json(dict(request))
        return self._form(request)

    def _json(self, payload: dict):
        kinds = [k for k in payload if k in JSON_KINDS + tuple(FILE_SUFFIXES)]
        if len(kinds) != 1:
            raise HTTPException(400, f"give exactly one input of {', '.join(self.inputs)} (got {sorted(payload)})")
        kind = kinds[0]
        if kind not in self.inputs:
            raise HTTPException(400, f"a '{self.meta['task']}' export takes {', '.join(self.inputs)}, not {kind}")
        if kind in FILE_SUFFIXES:
            raise HTTPException(400, f"send {kind} as a multipart form file field, not in JSON")
        value = payload[kind]
        if not isinstance(value, str):
            raise HTTPException(400, f"'{kind}' must be a string")
        sense = payload.get("sense")
        if sense is not None and not isinstance(sense, str):
            raise HTTPException(400, "'sense' must be a string such as iron.n.04")
        return kind, value, {"sense": sense}, None

    def _form(self, form):
        # "depth" is the input of a task that takes depth views (grasp6d), else grasp2d's option
        kinds = [k for k in form.keys() if (k in FILE_SUFFIXES or k in JSON_KINDS) and (k != "depth" or k in self.inputs)]
        if len(kinds) != 1:
            raise HTTPException(400, f"give exactly one input field of {', '.join(self.inputs)} (got {sorted(form.keys())})")
        kind = kinds[0]
        if kind not in self.inputs:
            raise HTTPException(400, f"a '{self.meta['task']}' export takes {', '.join(self.inputs)}, not {kind}")
        upload = form[kind]
        if isinstance(upload, str):
            if kind in JSON_KINDS:
                return kind, upload, {"sense": form.get("sense")}, None
            raise HTTPException(400, f"field '{kind}' must be a file upload")
        data = upload.file.read()
        if not data:
            raise HTTPException(400, f"field '{kind}' is an empty file")
        suffix = Path(upload.filename or "").suffix.lower() or CONTENT_SUFFIX.get(upload.content_type or "", "")
        if suffix not in FILE_SUFFIXES[kind]:
            raise HTTPException(415, f"'{kind}' must be one of {', '.join(FILE_SUFFIXES[kind])} "
                                     f"(from the file name or its content type), not {suffix or 'unknown'}")
        options = self._grasp_options(form)  # checked (and its depth written) before the other files
        fd, path = tempfile.mkstemp(suffix=suffix, prefix="graspkit-")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        camera = form.get("camera")
        if camera:
            text = camera if isinstance(camera, str) else camera.file.read().decode("utf-8", "replace")
            fd, cam_path = tempfile.mkstemp(suffix=".json", prefix="graspkit-camera-")
            with os.fdopen(fd, "w") as fh:
                fh.write(text)
            options["camera"] = cam_path
        options["upload_name"] = upload.filename or kind
        return kind, path, options, path

    def _grasp_options(self, form) -> dict:
        """grasp2d: an optional "depth" upload (.npy metres or 16-bit .png millimetres) and "top_k"."""
        options = {}
        depth, top_k = (None if "depth" in self.inputs else form.get("depth")), form.get("top_k")
        if (depth is not None or top_k is not None) and "depth" not in self.options:
            raise HTTPException(400, f"'depth' and 'top_k' go with a grasp2d export, not a '{self.meta['task']}' export")
        if top_k is not None:
            try:
                options["top_k"] = int(top_k)
            except (TypeError, ValueError):
                raise HTTPException(400, f"'top_k' must be a whole number, not {str(top_k)[:20]!r}") from None
            if options["top_k"] < 1:
                raise HTTPException(400, "'top_k' must be at least 1")
        if depth is not None:
            if isinstance(depth, str):
                raise HTTPException(400, "field 'depth' must be a file upload (.npy or .png)")
            suffix = Path(depth.filename or "").suffix.lower()
            if suffix not in (".npy", ".png"):
                raise HTTPException(415, f"'depth' must be .npy (metres) or .png (uint16 millimetres), not {suffix or 'unknown'}")
            fd, depth_path = tempfile.mkstemp(suffix=suffix, prefix="graspkit-depth-")
            with os.fdopen(fd, "wb") as fh:
                fh.write(depth.file.read())
            options["depth"] = depth_path
        return options

    def predict(self, x):
        from graspkit.results import public

        kind, value, options, tmp = x
        try:
            return public(self.predictor.predict_input(kind, value, options))
        except GraspkitError as exc:  # bad input: the same one line predict.py prints
            message = str(exc).replace(tmp, f"uploaded {options['upload_name']!r}") if tmp else str(exc)
            raise HTTPException(422, message) from None
        finally:
            for path in (tmp, options.get("camera"), options.get("depth")):
                if path:
                    Path(path).unlink(missing_ok=True)

    def encode_response(self, output):
        return {"result": output}


DRAIN_S = 10  # seconds a stopping server gives its in-flight requests (LitServe's uvicorn default: 30)


_MAIN_PID = None  # the process that called serve()


def _interrupt(signum, frame):
    """SIGTERM in the server's main process: LitServe's shutdown (it runs on KeyboardInterrupt).
    LitServe's API servers are forked and inherit this handler; uvicorn drains them on SIGTERM
    and then raises the signal again, which here ends them as SIGTERM's default does."""
    import os
    import signal

    if os.getpid() != _MAIN_PID:
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)
        return
    raise KeyboardInterrupt


def _stoppable() -> None:
    """SIGINT (Ctrl-C) and SIGTERM (what systemd, Docker and Kubernetes send) both run LitServe's
    own graceful shutdown: its API servers drain their requests and every worker is stopped.
    With SIGTERM's default action the main process alone died, and its workers lived on, orphaned,
    still answering on the port. SIGINT is restored even when the parent ignored or blocked it (a
    process inherits that: Lightning's interrupt handling, a shell's background job)."""
    import os
    import signal

    global _MAIN_PID
    _MAIN_PID = os.getpid()
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, _interrupt)


def serve(export_dir: str, host: str = "127.0.0.1", port: int = 8000, max_mb: float = 20.0,
          timeout: float = 30.0) -> None:
    from graspkit.export import read_meta, versions
    from graspkit.registry import get

    meta = read_meta(export_dir)  # a bad export fails here, before any worker starts
    from graspkit.onnx_io import session_options

    session_options()  # a bad GRASPKIT_ORT_SPIN fails here too, not in a worker
    _stoppable()
    spec = get(meta["task"])
    metadata = {"task": meta["task"], "model": meta.get("model"), "inputs": list(spec.inputs),
                "labels": meta.get("label_names"), "export": str(Path(export_dir).resolve()),
                "versions": {**(meta.get("versions") or {}), **{f"{k} (serving)": v for k, v in versions().items()}}}
    server = ls.LitServer(GraspkitAPI(str(export_dir)), accelerator="cpu", devices=1, workers_per_device=1,
                          timeout=timeout, model_metadata=metadata,
                          middlewares=[(RequestGuard, {"max_bytes": int(max_mb * 2**20)})])
    server.uvicorn_graceful_timeout = DRAIN_S
    server.run(host=host, port=int(port), generate_client_file=False)
