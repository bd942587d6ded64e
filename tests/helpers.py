"""Plain helpers the tests import (`from tests.helpers import ...`); fixtures live in conftest.py."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "data" / "text_grasps"
DESCRIPTIONS = DATA / "objectDescriptionsDataset"
VOTES = DATA / "objectLabelingDataset.csv"

def run_cli(*args, cwd=ROOT, timeout=900):
    """Run a CLI of the project the way a user does; returns the CompletedProcess."""
    env = {k: v for k, v in os.environ.items() if k != "GRASPKIT_DEBUG"}
    return subprocess.run([sys.executable, *map(str, args)], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=env)


def assert_one_line_error(proc):
    assert proc.returncode == 2, (proc.returncode, proc.stdout[-2000:], proc.stderr[-2000:])
    lines = [l for l in proc.stderr.splitlines() if l.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    assert "Traceback" not in proc.stderr


def compose_train(tmp_path, *overrides):
    """The real conf/train.yaml composed with overrides, writing into tmp_path (as a run would)."""
    from hydra import compose, initialize_config_dir
    from omegaconf import open_dict

    import graspkit.config  # noqa: F401  (resolvers)

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=list(overrides))
    with open_dict(cfg):
        cfg.paths.output_dir = str(tmp_path)
    return cfg


class Server:
    """`python -m graspkit serve EXPORT` on a free 127.0.0.1 port, as a user starts it: `with
    Server(export) as s:` waits for /health, `s.post(...)` / `s.get(...)` send real HTTP
    requests, and leaving the block stops it (SIGINT) and checks it exited cleanly."""

    def __init__(self, export, timeout=90):
        import socket

        with socket.socket() as sock:
            sock.bind(("127.0.0.1", 0))
            self.port = sock.getsockname()[1]
        self.export, self.timeout, self.url = export, timeout, f"http://127.0.0.1:{self.port}"

    def __enter__(self):
        import time

        env = {k: v for k, v in os.environ.items() if k != "GRASPKIT_DEBUG"}
        self.proc = subprocess.Popen([sys.executable, "-m", "graspkit", "serve", str(self.export), "--port", str(self.port)],
                                     cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited: {self.proc.stdout.read()[-2000:]}")
            try:
                if self.get("/health")[0] == 200:
                    return self
            except OSError:
                pass
            time.sleep(0.5)
        self.proc.kill()
        raise RuntimeError("server did not become healthy")

    def __exit__(self, *exc):
        import signal

        self.proc.send_signal(signal.SIGINT)
        try:
            self.returncode = self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise AssertionError("server did not shut down within 30 s")
        self.log = self.proc.stdout.read()
        return False

    def request(self, method, path, body=None, content_type=None):
        """(status, parsed JSON or text)."""
        import json
        import urllib.error
        import urllib.request

        headers = {"Content-Type": content_type} if content_type else {}
        req = urllib.request.Request(self.url + path, data=body, method=method, headers=headers)
        try:
            with urllib.request.urlopen(req, timeout=60) as resp:
                status, text = resp.status, resp.read().decode()
        except urllib.error.HTTPError as err:
            status, text = err.code, err.read().decode()
        try:
            return status, json.loads(text)
        except ValueError:
            return status, text

    def get(self, path):
        return self.request("GET", path)

    def post_json(self, payload):
        import json

        return self.request("POST", "/predict", json.dumps(payload).encode(), "application/json")

    def post_file(self, field, name, data, extra=None):
        boundary = "graspkitboundary7MA4YWxk"
        parts = []
        for key, value in (extra or {}).items():
            parts.append(f'--{boundary}\r\nContent-Disposition: form-data; name="{key}"\r\n\r\n{value}\r\n'.encode())
        parts.append(f'--{boundary}\r\nContent-Disposition: form-data; name="{field}"; filename="{name}"\r\n'
                     f"Content-Type: application/octet-stream\r\n\r\n".encode() + data + b"\r\n")
        body = b"".join(parts) + f"--{boundary}--\r\n".encode()
        return self.request("POST", "/predict", body, f"multipart/form-data; boundary={boundary}")
