"""Tokens and TLS as the CLI presents them: a coordinator with client
tokens and one serving TLS, both real processes on 127.0.0.1."""

from __future__ import annotations

import datetime
import ipaddress

import pytest
from harness import Cluster, run

import trivolve
from trivolve.client import check_url

SMALL = dict(generations=4, islands=1, migration_interval=2, population=6)
POINTS = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.4, 0.6), (0.7, 0.2), (0.2, 0.3)]


@pytest.fixture(scope="module")
def secured(tmp_path_factory):
    """A coordinator with client tokens (alice, bob, admin root) and a worker token."""
    d = tmp_path_factory.mktemp("tokens")
    (d / "clients").write_text("# client tokens\nalice:secret-a\nbob:secret-b\nroot:secret-r:admin\n")
    (d / "workers").write_text("w:secret-w\n")
    (d / "alice.token").write_text("alice:secret-a\n")
    (d / "worker.token").write_text("secret-w\n")
    cluster = Cluster(
        workers=1,
        coordinator_args=["--client-tokens", str(d / "clients"), "--worker-tokens", str(d / "workers")],
        worker_args=["--token-file", str(d / "worker.token")],
    )
    try:
        yield cluster.url, d
    finally:
        cluster.stop()


def test_without_a_valid_token_every_call_is_unauthenticated(secured, monkeypatch):
    url, _ = secured
    monkeypatch.delenv("TRIVOLVE_TOKEN", raising=False)
    for token in (None, "secret-x", "secret-w"):  # none, unknown, a worker's
        with trivolve.Client(url, token=token) as c:
            with pytest.raises(trivolve.TrivolveError) as e:
                c.jobs()
            assert e.value.code == "UNAUTHENTICATED"


def test_a_client_sees_only_its_own_jobs_and_an_admin_all(secured, monkeypatch):
    url, d = secured
    with trivolve.Client(url, token_file=d / "alice.token") as alice:
        job = alice.submit(POINTS, "mw", **SMALL)
        assert job.owner == "alice"
        assert alice.wait(job.job_id).state == "succeeded"
    monkeypatch.setenv("TRIVOLVE_TOKEN", "secret-b")
    with trivolve.Client(url) as bob:
        with pytest.raises(trivolve.TrivolveError) as e:
            bob.result(job.job_id)
        assert e.value.code == "NOT_FOUND"
        assert job.job_id not in [j.job_id for j in bob.jobs()]
    with trivolve.Client(url, token="secret-r") as root:
        assert root.job(job.job_id).owner == "alice"
        # The CLI with alice's token fetches what the client fetched.
        cli = run(["result", job.job_id, "--coordinator", url, "--token-file", str(d / "alice.token")])
        assert job.job_id in cli.stdout


def test_a_token_never_goes_in_plaintext_to_another_host():
    with pytest.raises(ValueError, match="plaintext"):
        trivolve.Client("http://10.1.2.3:7070", token="t")
    with pytest.raises(ValueError, match="is not accepted"):
        trivolve.Client("ftp://127.0.0.1:7070")
    with pytest.raises(ValueError, match="not a URL"):
        trivolve.Client("127.0.0.1:7070")
    assert check_url("HTTP://LOCALHOST:7070", token=True, allow_plaintext=False) == ("localhost:7070", False)
    assert check_url("http://[::1]:7070", token=True, allow_plaintext=False) == ("[::1]:7070", False)
    assert check_url("http://10.1.2.3:7070", token=True, allow_plaintext=True) == ("10.1.2.3:7070", False)
    assert check_url("https://example.org", token=True, allow_plaintext=False) == ("example.org:443", True)


def _certificates(d):
    """A CA and a certificate for 127.0.0.1 it signed (PEM files in `d`)."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import NameOID

    now = datetime.datetime.now(datetime.timezone.utc)
    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca_name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "trivolve test CA")])
    ca = (
        x509.CertificateBuilder()
        .subject_name(ca_name)
        .issuer_name(ca_name)
        .public_key(ca_key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(minutes=5))
        .not_valid_after(now + datetime.timedelta(days=1))
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(x509.KeyUsage(False, False, False, False, False, True, True, False, False), critical=True)
        .sign(ca_key, hashes.SHA256())
    )
    key = ec.generate_private_key(ec.SECP256R1())
    cert = (
        x509.CertificateBuilder()
        .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "127.0.0.1")]))
        .issuer_name(ca_name)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(minutes=5))
        .not_valid_after(now + datetime.timedelta(days=1))
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(x509.SubjectAlternativeName([x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]), critical=False)
        .sign(ca_key, hashes.SHA256())
    )
    pem = serialization.Encoding.PEM
    (d / "ca.pem").write_bytes(ca.public_bytes(pem))
    (d / "cert.pem").write_bytes(cert.public_bytes(pem))
    (d / "key.pem").write_bytes(key.private_bytes(pem, serialization.PrivateFormat.PKCS8, serialization.NoEncryption()))


def test_the_client_speaks_tls_verified_against_the_ca(tmp_path):
    pytest.importorskip("cryptography", reason="the TLS test makes its certificates with cryptography")
    _certificates(tmp_path)
    cluster = Cluster(
        workers=1,
        coordinator_args=["--tls-cert", str(tmp_path / "cert.pem"), "--tls-key", str(tmp_path / "key.pem")],
        worker_args=["--ca", str(tmp_path / "ca.pem")],
    )
    try:
        assert cluster.url.startswith("https://")
        with trivolve.Client(cluster.url, ca=tmp_path / "ca.pem") as c:
            job = c.submit(POINTS, "mw", **SMALL)
            assert c.wait(job.job_id).state == "succeeded"
        # Not trusting the CA, the client cannot connect.
        with pytest.raises(trivolve.TrivolveError) as e:
            trivolve.Client(cluster.url, connect_timeout=2)
        assert e.value.code == "UNAVAILABLE"
        with pytest.raises(ValueError, match="https"):
            trivolve.Client(cluster.url.replace("https", "http"), ca=tmp_path / "ca.pem")
    finally:
        cluster.stop()
