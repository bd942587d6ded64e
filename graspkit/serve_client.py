"""A client for `graspkit serve`, and a local server for scripts and tests:

    with LocalServer("logs/.../export") as s:      # python -m graspkit serve on a free port
        status, body = s.post_json({"text": "a pen"})
        status, body = s.post_file("image", "scene.npz", Path("scene.npz").read_bytes())

Standard library only (urllib): it imports nothing of the model stack.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

from graspkit.root import REPO_ROOT


class Client:
    def __init__(self, url: str):
        self.url = url.rstrip("/")

    def request(self, method: str, path: str, body: bytes | None = None, content_type: str | None = None,
                timeout: float = 60) -> tuple[int, object]:
        """(status, parsed JSON or text)."""
        headers = {"Content-Type": content_type} if content_type else {}
        req = urllib.request.Request(self.url + path, data=body, method=method, headers=headers)
        try:
            with urllib.request.urlopen(req, timeout=timeout) as resp:
                status, text = resp.status, resp.read().decode()
        except urllib.error.HTTPError as err:
            with err:  # closes the connection now, not when the error is collected
                status, text = err.code, err.read().decode()
        try:
            return status, json.loads(text)
        except ValueError:
            return status, text

    def get(self, path: str):
        return self.request("GET", path)

    def post_json(self, payload: dict):
        return self.request("POST", "/predict", json.dumps(payload).encode(), "application/json")

    def post_file(self, field: str, name: str, data: bytes, extra: dict | None = None, files: dict | None = None):
        """A multipart upload: the file under `field`, plus plain fields (e.g. camera JSON) and
        other files (`files`: field -> (file name, bytes), e.g. a grasp2d depth image)."""
        boundary = "graspkitboundary7MA4YWxk"
        parts = [f'--{boundary}\r\nContent-Disposition: form-data; name="{k}"\r\n\r\n{v}\r\n'.encode()
                 for k, v in (extra or {}).items()]
        for key, (fname, payload) in {field: (name, data), **(files or {})}.items():
            parts.append(f'--{boundary}\r\nContent-Disposition: form-data; name="{key}"; filename="{fname}"\r\n'
                         f"Content-Type: application/octet-stream\r\n\r\n".encode() + payload + b"\r\n")
        body = b"".join(parts) + f"--{boundary}--\r\n".encode()
        return self.request("POST", "/predict", body, f"multipart/form-data; boundary={boundary}")


class LocalServer(Client):
    """`python -m graspkit serve EXPORT` on a free 127.0.0.1 port; entering waits for /health,
    leaving stops it with `stop_signal` (SIGINT: Ctrl-C; SIGTERM) and keeps its exit code and log."""

    def __init__(self, export, timeout: float = 90, stop_signal: int = signal.SIGINT):
        with socket.socket() as sock:
            sock.bind(("127.0.0.1", 0))
            self.port = sock.getsockname()[1]
        super().__init__(f"http://127.0.0.1:{self.port}")
        self.export, self.timeout, self.stop_signal = export, timeout, stop_signal
        self.returncode, self.log = None, ""

    def __enter__(self):
        env = {k: v for k, v in os.environ.items() if k != "GRASPKIT_DEBUG"}
        # its own process group: a server that does not stop is killed with its workers
        self.proc = subprocess.Popen([sys.executable, "-m", "graspkit", "serve", str(self.export), "--port", str(self.port)],
                                     cwd=REPO_ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                     start_new_session=True)
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited: {self.proc.stdout.read()[-2000:]}")
            try:
                if self.get("/health")[0] == 200:
                    return self
            except OSError:
                pass
            time.sleep(0.25)
        os.killpg(self.proc.pid, signal.SIGKILL)
        raise RuntimeError("server did not become healthy")

    # LitServe's own shutdown may take the server's drain time (graspkit.serve.DRAIN_S) plus 5 s per worker
    SHUTDOWN_S = 60

    def __exit__(self, *exc):
        self.proc.send_signal(self.stop_signal)
        try:
            self.returncode = self.proc.wait(timeout=self.SHUTDOWN_S)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)
            log = self.proc.communicate(timeout=10)[0] or ""
            raise RuntimeError(f"server did not shut down within {self.SHUTDOWN_S} s; its log ends: "
                               f"{log[-1500:]!r}") from None
        self.log = self.proc.stdout.read()
        return False
