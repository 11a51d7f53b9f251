"""DDS Security documents from deploy/security/policy.yaml (the one topic -> writer/reader table).

  permissions.py governance --protection encrypt|sign --out FILE
  permissions.py permissions --identity NAME --subject "CN=NAME,O=LOLA" --out FILE
  permissions.py all --organization ORG --protection encrypt|sign --out DIR  # all of them
  permissions.py identities                     # the identity names, one a line
  permissions.py identity --graph G --component C   # the identity compose --secure gives C

Imported by the launcher (identity_for) and by the tests' checks (load). Errors name the
policy file and the key, and exit non-zero.
"""

import argparse
import os
import sys
from xml.sax.saxutils import escape

import yaml

POLICY = os.path.join(os.path.dirname(os.path.abspath(__file__)), "policy.yaml")
PROTECTIONS = ("encrypt", "sign")
# Domains the grants and the governance cover: every id the project uses (DDS allows 0-232).
DOMAIN_RANGE = (0, 232)
# Grants are valid while the certificates are (make-certs signs them for 10 years from
# 2026); a permissions document's validity is checked at every participant creation.
VALIDITY = ("2026-01-01T00:00:00", "2036-12-31T23:59:59")


class PolicyError(Exception):
    pass


def load(path=POLICY):
    """The policy as {prefix, identities: {name: {participant, publish, subscribe}}, graphs}."""
    try:
        with open(path, encoding="utf-8") as stream:
            document = yaml.safe_load(stream)
    except OSError as error:
        raise PolicyError(f"{path}: {error.strerror}") from None
    except yaml.YAMLError as error:
        raise PolicyError(f"{path}: not YAML: {error}") from None
    if not isinstance(document, dict) or not isinstance(document.get("identities"), dict):
        raise PolicyError(f"{path}: needs a mapping 'identities'")
    prefix = document.get("prefix", "")
    identities = {}
    for name, entry in document["identities"].items():
        if not isinstance(entry, dict):
            raise PolicyError(f"{path}: identities.{name}: not a mapping")
        unknown = set(entry) - {"participant", "publish", "subscribe"}
        if unknown:
            raise PolicyError(f"{path}: identities.{name}: unknown key {sorted(unknown)[0]}")
        topics = {}
        for key in ("publish", "subscribe"):
            value = entry.get(key, [])
            if not isinstance(value, list) or not all(isinstance(t, str) for t in value):
                raise PolicyError(f"{path}: identities.{name}.{key}: not a list of topic names")
            if len(set(value)) != len(value):
                raise PolicyError(f"{path}: identities.{name}.{key}: a topic is listed twice")
            topics[key] = [prefix + t for t in value]
        if not isinstance(entry.get("participant"), str):
            raise PolicyError(f"{path}: identities.{name}.participant: missing (the node's name)")
        identities[name] = {"participant": entry["participant"], **topics}
    graphs = document.get("graphs", {}) or {}
    for graph_name, mapping in graphs.items():
        for component, identity in (mapping or {}).items():
            if identity not in identities:
                raise PolicyError(f"{path}: graphs.{graph_name}.{component}: no identity '{identity}'")
    return {"prefix": prefix, "identities": identities, "graphs": graphs}


def identity_for(policy, graph_name, component):
    """The identity of graph component `component` (its own name unless graphs: says)."""
    identity = (policy["graphs"].get(graph_name) or {}).get(component, component)
    if identity not in policy["identities"]:
        raise PolicyError(f"{POLICY}: graph '{graph_name}' component '{component}' has no identity "
                          f"(add identities.{component} or graphs.{graph_name}.{component})")
    return identity


def _domains(indent):
    return (f"{indent}<domains><id_range><min>{DOMAIN_RANGE[0]}</min>"
            f"<max>{DOMAIN_RANGE[1]}</max></id_range></domains>\n")


def governance(protection):
    """The domain governance: nobody unauthenticated joins, discovery and liveliness are
    encrypted, every topic needs read and write permission, and the samples are encrypted or
    signed (`protection`: deploy/security/README.md has the measurement behind the choice)."""
    if protection not in PROTECTIONS:
        raise PolicyError(f"--protection: '{protection}' is not one of {', '.join(PROTECTIONS)}")
    kind = protection.upper()
    why = ("AES-GCM encryption of every sample and submessage: measured to cost no more than GMAC "
           "signing on the 1 kHz topics (both are AES-GCM work per sample; having security at all is "
           "what costs: deploy/security/README.md), so confidentiality comes at no extra price"
           if protection == "encrypt" else
           "GMAC signing only (integrity and origin, no confidentiality): for measuring the cost of "
           "encryption against it (deploy/security/README.md)")
    return f"""<?xml version="1.0" encoding="utf-8"?>
<!-- Generated by deploy/security/make-certs from deploy/security/policy.yaml; do not edit. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
{_domains("      ")}      <!-- A participant without a certificate of the project CA is ignored: it discovers
           nothing and nothing it sends is accepted. -->
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <!-- Joining needs a valid permissions document too, not only a certificate. -->
      <enable_join_access_control>true</enable_join_access_control>
      <!-- Discovery and liveliness of the builtin endpoints: who is on the bus is not public. -->
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <!-- Whole RTPS messages are not protected again: every submessage of the user topics
           already is (metadata_protection_kind below), and doing both would cost twice. -->
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <!-- {escape(why)} -->
          <metadata_protection_kind>{kind}</metadata_protection_kind>
          <data_protection_kind>{kind}</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"""


def permissions(policy, identity, subject):
    """The permissions document of `identity`: one grant for the certificate `subject`
    (RFC 2253, as `openssl x509 -subject -nameopt RFC2253` prints it), allowing exactly its
    topics of the policy and denying everything else."""
    if identity not in policy["identities"]:
        raise PolicyError(f"{POLICY}: no identity '{identity}' (identities: "
                          f"{', '.join(policy['identities'])})")
    entry = policy["identities"][identity]

    def topics(kind):
        if not entry[kind]:
            return ""
        names = "".join(f"            <topic>{escape(t)}</topic>\n" for t in entry[kind])
        return f"        <{kind}>\n          <topics>\n{names}          </topics>\n        </{kind}>\n"

    return f"""<?xml version="1.0" encoding="utf-8"?>
<!-- Generated by deploy/security/make-certs from deploy/security/policy.yaml (identity
     {escape(identity)}); do not edit. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="{escape(identity)}">
      <subject_name>{escape(subject)}</subject_name>
      <validity><not_before>{VALIDITY[0]}</not_before><not_after>{VALIDITY[1]}</not_after></validity>
      <allow_rule>
{_domains("        ")}{topics("publish")}{topics("subscribe")}      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
"""


def main(argv):
    parser = argparse.ArgumentParser(prog="permissions.py", description=__doc__.splitlines()[0])
    parser.add_argument("--policy", default=POLICY, metavar="FILE")
    verbs = parser.add_subparsers(dest="verb", required=True)
    gov = verbs.add_parser("governance")
    gov.add_argument("--protection", default="encrypt")
    gov.add_argument("--out", required=True)
    perm = verbs.add_parser("permissions")
    perm.add_argument("--identity", required=True)
    perm.add_argument("--subject", required=True)
    perm.add_argument("--out", required=True)
    every = verbs.add_parser("all", help="governance.xml and every IDENTITY/permissions.xml in --out")
    every.add_argument("--protection", default="encrypt")
    every.add_argument("--organization", required=True, help="the certificates' O= (subject CN=identity,O=...)")
    every.add_argument("--out", required=True)
    verbs.add_parser("identities")
    ident = verbs.add_parser("identity")
    ident.add_argument("--graph", required=True)
    ident.add_argument("--component", required=True)
    args = parser.parse_args(argv)
    try:
        policy = load(args.policy)
        if args.verb == "identities":
            print("\n".join(policy["identities"]))
        elif args.verb == "identity":
            print(identity_for(policy, args.graph, args.component))
        elif args.verb == "all":
            # One process for every document: make-certs runs on loaded test machines, where
            # each interpreter start costs.
            with open(os.path.join(args.out, "governance.xml"), "w", encoding="utf-8") as stream:
                stream.write(governance(args.protection))
            for identity in policy["identities"]:
                os.makedirs(os.path.join(args.out, identity), exist_ok=True)
                # The RFC 2253 form of the subject make-certs gives the certificate
                # (/O=ORG/CN=identity): the most specific part first.
                subject = f"CN={identity},O={args.organization}"
                with open(os.path.join(args.out, identity, "permissions.xml"), "w",
                          encoding="utf-8") as stream:
                    stream.write(permissions(policy, identity, subject))
        else:
            text = (governance(args.protection) if args.verb == "governance"
                    else permissions(policy, args.identity, args.subject))
            with open(args.out, "w", encoding="utf-8") as stream:
                stream.write(text)
    except PolicyError as error:
        print(f"permissions.py: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
