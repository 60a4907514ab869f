"""Batches on workers that cannot read the tests, over TLS, and a local cluster on loopback.

One cluster serves the module: a ``dask scheduler`` speaking TLS on
127.0.0.1 with certificates made here, and one ``dask worker`` process
started in a folder of its own. The batch's coordinator (this process)
reads each test and moves the file away at once, so a worker that tried to
read it would fail; the fits must all the same be done, and equal to the
same fits run in this process.
"""

from __future__ import annotations

import datetime
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("distributed", reason="crashlpm batch runs on dask.distributed")

from batch_helpers import rows, write_manifest

pytestmark = pytest.mark.slow

QUIET_ENV = {**os.environ, "DASK_DISTRIBUTED__LOGGING__DISTRIBUTED": "error"}
LOOPBACK = "127.0.0.1"


# -- certificates --------------------------------------------------------------------------

def _certs_with_cryptography(folder: Path) -> dict[str, Path]:
    import ipaddress

    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

    now = datetime.datetime.now(datetime.UTC)

    def name(cn):
        return x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, cn)])

    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca = (x509.CertificateBuilder().subject_name(name("crashlpm test CA"))
          .issuer_name(name("crashlpm test CA")).public_key(ca_key.public_key())
          .serial_number(x509.random_serial_number())
          .not_valid_before(now - datetime.timedelta(minutes=5))
          .not_valid_after(now + datetime.timedelta(days=1))
          .add_extension(x509.BasicConstraints(ca=True, path_length=None), critical=True)
          .add_extension(x509.KeyUsage(True, False, False, False, False, True, True, False,
                                       False), critical=True)
          .add_extension(x509.SubjectKeyIdentifier.from_public_key(ca_key.public_key()),
                         critical=False)
          .sign(ca_key, hashes.SHA256()))
    key = ec.generate_private_key(ec.SECP256R1())
    cert = (x509.CertificateBuilder().subject_name(name(LOOPBACK)).issuer_name(ca.subject)
            .public_key(key.public_key()).serial_number(x509.random_serial_number())
            .not_valid_before(now - datetime.timedelta(minutes=5))
            .not_valid_after(now + datetime.timedelta(days=1))
            .add_extension(x509.SubjectAlternativeName(
                [x509.IPAddress(ipaddress.ip_address(LOOPBACK))]), critical=False)
            .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
            .add_extension(x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH,
                                                  ExtendedKeyUsageOID.CLIENT_AUTH]),
                           critical=False)
            .add_extension(x509.AuthorityKeyIdentifier.from_issuer_public_key(
                ca_key.public_key()), critical=False)
            .sign(ca_key, hashes.SHA256()))
    out = {"ca": folder / "ca.pem", "cert": folder / "node.pem", "key": folder / "node.key"}
    out["ca"].write_bytes(ca.public_bytes(serialization.Encoding.PEM))
    out["cert"].write_bytes(cert.public_bytes(serialization.Encoding.PEM))
    out["key"].write_bytes(key.private_bytes(serialization.Encoding.PEM,
                                             serialization.PrivateFormat.PKCS8,
                                             serialization.NoEncryption()))
    return out


def _certs_with_openssl(folder: Path) -> dict[str, Path]:
    ext = folder / "node.ext"
    ext.write_text(f"subjectAltName=IP:{LOOPBACK}\nbasicConstraints=critical,CA:FALSE\n"
                   "keyUsage=critical,digitalSignature,keyEncipherment\n"
                   "extendedKeyUsage=serverAuth,clientAuth\n"
                   "subjectKeyIdentifier=hash\nauthorityKeyIdentifier=keyid,issuer\n")

    def run(*args):
        subprocess.run(["openssl", *args], cwd=folder, check=True, capture_output=True)

    run("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", "ca.key", "-out",
        "ca.pem", "-days", "1", "-subj", "/CN=crashlpm test CA")
    run("req", "-newkey", "rsa:2048", "-nodes", "-keyout", "node.key", "-out", "node.csr",
        "-subj", f"/CN={LOOPBACK}")
    run("x509", "-req", "-in", "node.csr", "-CA", "ca.pem", "-CAkey", "ca.key",
        "-CAcreateserial", "-out", "node.pem", "-days", "1", "-extfile", "node.ext")
    return {"ca": folder / "ca.pem", "cert": folder / "node.pem", "key": folder / "node.key"}


def make_certs(folder: Path) -> dict[str, Path]:
    """A CA and one certificate for 127.0.0.1 (server and client), made here."""
    try:
        import cryptography  # noqa: F401
    except ImportError:
        if shutil.which("openssl") is None:
            pytest.skip("no way to make test certificates: neither the 'cryptography' "
                        "package nor the openssl command is installed")
        return _certs_with_openssl(folder)
    return _certs_with_cryptography(folder)


# -- the cluster -----------------------------------------------------------------------------

def _wait(pred, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = pred()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


@pytest.fixture(scope="module")
def tls_cluster(tmp_path_factory):
    """A TLS scheduler on 127.0.0.1 and one worker process started in a folder of its own."""
    base = tmp_path_factory.mktemp("tls-cluster")
    certs = make_certs(base)
    tls = ["--tls-ca-file", str(certs["ca"]), "--tls-cert", str(certs["cert"]),
           "--tls-key", str(certs["key"])]
    info = base / "scheduler.json"
    away = base / "worker-home"
    away.mkdir()
    procs = [subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--no-dashboard",
                               "--protocol", "tls", "--host", LOOPBACK, "--port", "0",
                               "--scheduler-file", str(info), *tls],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              env=QUIET_ENV, cwd=base)]
    try:
        _wait(lambda: info.exists() and info.stat().st_size > 0, 60, "the scheduler file")
        address = json.loads(info.read_text())["address"]
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "dask", "worker", address, "--nthreads", "1",
             "--nworkers", "1", "--no-dashboard", "--no-nanny", "--host", LOOPBACK, *tls],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=QUIET_ENV, cwd=away))
        from distributed import Client

        from crashlpm.batch.runner import security_of

        security = security_of(address, {k: str(v) for k, v in certs.items()})
        with Client(address, timeout="30s", security=security) as client:
            client.wait_for_workers(1, timeout=60)
        yield {"address": address, "certs": certs, "security": security, "worker_cwd": away}
    finally:
        # the worker is killed (a graceful close waits on the scheduler going away at
        # the same time: seconds for nothing), then the scheduler is stopped
        for p in procs[1:]:
            p.kill()
        procs[0].terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def _demo_csv(path: Path) -> Path:
    """The embedded test's vehicle channel as a CSV file (m/s^2)."""
    from crashlpm.io.embedded import load_demo

    ch = load_demo().channel(1)
    table = np.column_stack([ch.time, ch.values])
    np.savetxt(path, table, delimiter=",", header="time,vehicle_x", comments="",
               fmt="%.9g")
    return path


FIT = ('model = "kelvin-linear"\noptimizer = "de"\nunit = "m/s2"\nchannel = 1\n'
       'mass_kg = 1500\nspeed_kmh = 56\nsettings = { max_generations = 40 }\n')


def test_workers_never_read_the_tests(tmp_path, tls_cluster, monkeypatch, capsys):
    """The coordinator reads each test, then the file is gone: the fits run all the same."""
    import crashlpm.batch.runner as runner
    from crashlpm.batch.manifest import read_manifest
    from crashlpm.batch.tasks import run_fit
    from crashlpm.cli.main import main

    lab = tmp_path / "lab"
    (lab / "tests").mkdir(parents=True)
    for i in range(2):
        _demo_csv(lab / "tests" / f"sled-{i}.csv")
    body = "".join(f'[[fit]]\nname = "sled-{i}"\npath = "tests/sled-{i}.csv"\nseed = {i}\n'
                   f'predict_speeds_kmh = [40, 64]\n' for i in range(2))
    manifest = write_manifest(lab, body, defaults=FIT)
    # the same fits in this process, from the files, before they go
    direct = {t.name: run_fit(t.config) for t in read_manifest(manifest).fits()}
    assert all(d["ok"] for d in direct.values())
    moved = tmp_path / "coordinator-only"
    moved.mkdir()
    real = runner.prepare_test
    read_here = []

    def read_then_hide(cfg):
        out = real(cfg)
        read_here.append(cfg["path"])
        shutil.move(cfg["path"], moved / Path(cfg["path"]).name)  # no longer readable anywhere
        return out

    monkeypatch.setattr(runner, "prepare_test", read_then_hide)
    certs = tls_cluster["certs"]
    rc = main(["batch", str(manifest), "--scheduler", tls_cluster["address"],
               "--tls-ca", str(certs["ca"]), "--tls-cert", str(certs["cert"]),
               "--tls-key", str(certs["key"]), "--json", "--quiet"])
    summary = json.loads(capsys.readouterr().out)
    assert rc == 0, summary["failures"]
    assert summary["workers"].startswith(f"scheduler {tls_cluster['address']}")
    assert summary["counts"]["fit"]["done"] == 2 and summary["counts"]["predict"]["done"] == 2
    assert len(read_here) == 2 and not any(Path(p).exists() for p in read_here)
    got = {r["name"]: r for r in rows(lab / "crashlpm.sqlite")}
    for name, want in direct.items():
        row = got[name]
        # done on the worker process, not here
        assert row["status"] == "done" and not row["worker"].endswith(f":{os.getpid()}")
        assert json.loads(row["result_json"])["parameters"] == want["result"]["parameters"]
        assert row["cost"] == want["result"]["cost"]

    # the control: a worker asked to read a test itself fails, naming the path
    from distributed import Client

    with Client(tls_cluster["address"], security=tls_cluster["security"]) as client:
        assert client.run(os.getcwd) == {w: str(tls_cluster["worker_cwd"])
                                        for w in client.scheduler_info()["workers"]}
        cfg = dict(json.loads(got["sled-0"]["config_json"]))
        assert not client.submit(os.path.exists, cfg["path"], pure=False).result()
        alone = client.submit(run_fit, cfg, pure=False).result()
    assert not alone["ok"] and cfg["path"] in alone["error"]


def test_a_tls_scheduler_refuses_a_client_without_certificates(tmp_path, tls_cluster):
    from crashlpm.batch.runner import run_batch
    from crashlpm.errors import InputError

    manifest = write_manifest(tmp_path, '[[fit]]\nname = "a"\n')
    plain = tls_cluster["address"].replace("tls://", "tcp://")
    with pytest.raises(InputError, match="cannot reach the Dask scheduler"):
        run_batch(manifest, scheduler=plain, connect_timeout_s=3)
    # tls:// without certificates (none in Dask's configuration either)
    with pytest.raises(InputError, match="speaks TLS: give --tls-ca, --tls-cert and --tls-key"):
        run_batch(manifest, scheduler=tls_cluster["address"], connect_timeout_s=3)
    # a certificate the scheduler's CA did not sign
    other = make_certs(tmp_path)
    with pytest.raises(InputError, match="cannot reach the Dask scheduler"):
        run_batch(manifest, scheduler=tls_cluster["address"], connect_timeout_s=3,
                  tls={k: str(v) for k, v in other.items()})
    with pytest.raises(InputError, match="--tls-ca, --tls-cert and --tls-key together"):
        run_batch(manifest, scheduler=tls_cluster["address"],
                  tls={"ca": str(tls_cluster["certs"]["ca"])})
    with pytest.raises(InputError, match="are for a tls:// scheduler"):
        run_batch(manifest, tls={k: str(v) for k, v in tls_cluster["certs"].items()})


def test_the_local_cluster_listens_on_loopback_only():
    """Scheduler, nanny and worker, and their HTTP servers: every listening socket is 127.0.0.1."""
    psutil = pytest.importorskip("psutil")
    from crashlpm.batch.runner import _Dask

    ex = _Dask(1, None)
    try:
        info = ex.client.scheduler_info()
        addresses = [info["address"], *info["workers"],
                     *(w.get("nanny") for w in info["workers"].values() if w.get("nanny"))]
        assert len(addresses) == 3  # scheduler, worker, nanny
        for a in addresses:
            assert a.startswith(f"tcp://{LOOPBACK}:"), a
        workers = list(ex.client.run(os.getpid).values())
        procs = [psutil.Process(os.getpid()), *(psutil.Process(p) for p in workers),
                 *(psutil.Process(p).parent() for p in workers)]
        listening = [(p.pid, c.laddr) for p in procs for c in p.net_connections(kind="inet")
                     if c.status == psutil.CONN_LISTEN]
        ports = {int(a.rsplit(":", 1)[1]) for a in addresses}
        assert ports <= {addr.port for _, addr in listening}
        assert all(addr.ip == LOOPBACK for _, addr in listening), listening
    finally:
        ex.close()
