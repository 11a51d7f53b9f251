"""`deploy/compose run|up --secure`: every component of a graph gets the security material
of its identity (deploy/security/README.md).

The launcher calls `apply(args, graph, root)` on a loaded graph; every component
then starts with LOLA_SECURITY_DIR (the make-certs directory) and LOLA_SECURITY_IDENTITY
(its identity in policy.yaml), which components/bus reads (lola/bus/security.hpp).
"""

import dataclasses
import os
import subprocess

import graph as graph_module
import permissions

MAKE_CERTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "make-certs")
# The material is made again when one of these is newer than it.
SOURCES = (MAKE_CERTS, permissions.POLICY, permissions.__file__)


def default_dir(root):
    return os.path.join(root, "build", "security")


def ensure_material(security_dir, *, explicit):
    """The make-certs directory to use: an explicit --security-dir must exist already; the
    default one is (re)made when it is missing or older than the policy."""
    stamp = os.path.join(security_dir, "protection")
    if explicit:
        if not os.path.exists(stamp):
            raise graph_module.GraphError(
                [f"--security-dir {security_dir}: no make-certs output there "
                 f"(run deploy/security/make-certs --out {security_dir})"])
        return security_dir
    made = os.path.getmtime(stamp) if os.path.exists(stamp) else None
    if made is None or any(os.path.getmtime(source) > made for source in SOURCES):
        done = subprocess.run([MAKE_CERTS, "--out", security_dir], capture_output=True, text=True)
        if done.returncode != 0:
            raise graph_module.GraphError([f"{MAKE_CERTS}: {(done.stderr or done.stdout).strip()}"])
        print(done.stdout.strip(), flush=True)
    return security_dir


def secure(loaded, security_dir, *, explicit=False):
    """The graph `loaded` with every component's identity and the security directory in its
    environment. GraphError names a component without an identity."""
    security_dir = os.path.abspath(ensure_material(security_dir, explicit=explicit))
    try:
        policy = permissions.load()
    except permissions.PolicyError as error:
        raise graph_module.GraphError([str(error)]) from None
    components, problems = {}, []
    where = "compose --secure"
    for name, spec in loaded.components.items():
        try:
            identity = permissions.identity_for(policy, loaded.name, name)
        except permissions.PolicyError as error:
            problems.append(str(error))
            continue
        if not os.path.exists(os.path.join(security_dir, identity, "cert.pem")):
            problems.append(f"{security_dir}: no certificate for identity '{identity}' "
                            f"(component {name}); run make-certs again")
            continue
        env = dict(spec.env)
        env["LOLA_SECURITY_DIR"] = graph_module.Template(security_dir.replace("$", "$$"), where)
        env["LOLA_SECURITY_IDENTITY"] = graph_module.Template(identity, where)
        components[name] = dataclasses.replace(spec, env=env)
    if problems:
        raise graph_module.GraphError(problems)
    return dataclasses.replace(loaded, components=components)


def apply(args, loaded, root):
    """`loaded` secured when the verb's arguments say --secure (--security-dir DIR: that
    make-certs output; default build/security, made as needed), else `loaded` itself."""
    if not getattr(args, "secure", False):
        if getattr(args, "security_dir", None):
            raise graph_module.GraphError(["--security-dir needs --secure"])
        return loaded
    explicit = bool(getattr(args, "security_dir", None))
    return secure(loaded, args.security_dir if explicit else default_dir(root), explicit=explicit)


def add_arguments(parser):
    parser.add_argument("--secure", action="store_true",
                        help="DDS Security: authentication, access control by policy.yaml, "
                             "encryption (deploy/security/README.md)")
    parser.add_argument("--security-dir", metavar="DIR",
                        help="--secure: this make-certs output (default: build/security, "
                             "made when missing or older than deploy/security/policy.yaml)")
