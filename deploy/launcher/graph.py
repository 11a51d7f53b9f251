"""Loading and validation of graph files (deploy/graphs/*.yaml; schema in deploy/README.md).

A graph is checked completely before anything starts. Every problem is reported as
`FILE:LINE: key.path: what is wrong`, with the line taken from the YAML node, and all problems
of a file are reported at once.
"""

import dataclasses
import os
import re
import shutil

import yaml

BUILTIN_VARS = ("domain", "run_dir", "root", "bin")
RESTART_POLICIES = ("always", "on-failure", "never")
DEFAULT_READY_TIMEOUT_S = 10.0
DEFAULT_STOP_TIMEOUT_S = 3.0  # compose's SIGINT, then SIGTERM after this (a component's stop_timeout_s)

_NAME_RE = re.compile(r"[A-Za-z][A-Za-z0-9_-]*\Z")
_VAR_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
# "$$" is a literal "$"; "${name}" is a reference; any other "${" is malformed.
_REFERENCE_RE = re.compile(r"\$(?:(\$)|\{([A-Za-z_][A-Za-z0-9_]*)\}|(\{))")

_TAG = "tag:yaml.org,2002:"
_TOP_KEYS = ("name", "description", "vars", "components")
_COMPONENT_KEYS = ("executable", "args", "env", "depends_on", "ready", "restart", "required",
                   "exits_graph", "stop_timeout_s")
_READY_KEYS = ("line", "timeout_s")
_RESTART_KEYS = ("policy", "backoff_s", "backoff_max_s", "max_retries")


class GraphError(Exception):
    """Problems found in a graph file, one `FILE:LINE: key.path: message` per entry."""

    def __init__(self, problems):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


@dataclasses.dataclass(frozen=True)
class Template:
    """A string of the graph file that may hold ${var} references, and where it was written."""
    text: str
    where: str  # "FILE:LINE: key.path", the prefix of any message about this string

    def substitute(self, values):
        def replace(match):
            return "$" if match.group(1) else values[match.group(2)]
        return _REFERENCE_RE.sub(replace, self.text)


@dataclasses.dataclass(frozen=True)
class Ready:
    line: str  # the exact stdout line that means "ready"
    timeout_s: float


@dataclasses.dataclass(frozen=True)
class Restart:
    policy: str = "never"
    backoff_s: float = 0.2  # first delay; doubles with every consecutive restart
    backoff_max_s: float = 5.0
    max_retries: int | None = None  # consecutive restarts allowed; None = no limit


@dataclasses.dataclass(frozen=True)
class ComponentSpec:
    name: str
    executable: Template
    args: tuple  # of Template
    env: dict  # name -> Template
    depends_on: tuple  # of component names
    ready: Ready | None  # None: ready as soon as it is spawned
    restart: Restart
    required: bool
    exits_graph: bool
    stop_timeout_s: float = DEFAULT_STOP_TIMEOUT_S  # from SIGINT to SIGTERM when compose stops it


@dataclasses.dataclass(frozen=True)
class Launch:
    """The command line of one component once the run's values are known."""
    executable: str  # absolute path
    args: tuple
    env: dict


@dataclasses.dataclass(frozen=True)
class Graph:
    path: str
    name: str
    description: str
    vars: dict  # name -> value, defaults with the --var overrides applied
    components: dict  # name -> ComponentSpec, in file order
    start_order: tuple  # component names, every one after its dependencies

    def resolve(self, *, domain, run_dir, root, bin_dir):
        """Substitutes the run's values and finds the executables: name -> Launch.

        Raises GraphError when an executable does not exist, so that nothing starts.
        """
        values = dict(self.vars, domain=str(domain), run_dir=run_dir, root=root, bin=bin_dir)
        launches, problems = {}, []
        for name, spec in self.components.items():
            executable = _find_executable(spec.executable.substitute(values), root, bin_dir)
            if isinstance(executable, _Missing):
                problems.append(f"{spec.executable.where}: {executable.reason}")
                continue
            launches[name] = Launch(
                executable=executable,
                args=tuple(arg.substitute(values) for arg in spec.args),
                env={key: value.substitute(values) for key, value in spec.env.items()})
        if problems:
            raise GraphError(problems)
        return launches

    def resolved_document(self, launches):
        """The graph as it is run (values substituted, defaults filled in), for graph.yaml."""
        def escape(text):  # keeps the document a loadable graph
            return text.replace("$", "$$")

        components = {}
        for name, spec in self.components.items():
            launch = launches[name]
            entry = {"executable": escape(launch.executable),
                     "args": [escape(arg) for arg in launch.args],
                     "env": {key: escape(value) for key, value in launch.env.items()},
                     "depends_on": list(spec.depends_on)}
            if spec.ready:
                entry["ready"] = dataclasses.asdict(spec.ready)
            entry["restart"] = {k: v for k, v in dataclasses.asdict(spec.restart).items()
                                if v is not None}
            entry["required"] = spec.required
            entry["exits_graph"] = spec.exits_graph
            entry["stop_timeout_s"] = spec.stop_timeout_s
            components[name] = entry
        return {"name": self.name, "description": self.description,
                "vars": {key: escape(value) for key, value in self.vars.items()},
                "components": components}


def load(path, overrides=None):
    """Reads and validates a graph file; overrides (from --var) replace declared var values."""
    try:
        with open(path, encoding="utf-8") as stream:
            text = stream.read()
    except OSError as error:
        raise GraphError([f"{path}: cannot read the graph file: {error.strerror}"]) from None
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        context = f" ({error.context})" if error.context else ""
        if error.context and error.context_mark and error.problem_mark \
                and error.context_mark.line != error.problem_mark.line:
            # the construct that is left open is often where the mistake is
            context = f" ({error.context} at {path}:{error.context_mark.line + 1})"
        raise GraphError([f"{path}:{mark.line + 1}: YAML syntax error: {error.problem}{context}"
                          ]) from None
    except yaml.YAMLError as error:
        raise GraphError([f"{path}: YAML error: {error}"]) from None
    if root is None:
        raise GraphError([f"{path}:1: the file is empty; a graph needs 'name' and 'components'"])
    return _Checker(path).graph(root, overrides or {})


class _Missing:
    def __init__(self, reason):
        self.reason = reason


def _find_executable(command, root, bin_dir):
    """A name is looked up in bin_dir, then on PATH; a path is taken relative to root."""
    if "/" in command:
        path = os.path.normpath(os.path.join(root, command))
        if os.path.isfile(path) and os.access(path, os.X_OK):
            return path
        return _Missing(f"'{command}' is not an executable file ({path})")
    candidate = os.path.join(bin_dir, command)
    if os.path.isfile(candidate) and os.access(candidate, os.X_OK):
        return candidate
    found = shutil.which(command)
    if found:
        return os.path.abspath(found)
    return _Missing(f"'{command}' not found in {bin_dir} nor on PATH (is the project built?)")


class _Checker:
    """Walks the composed YAML node tree, collecting problems with their file and line."""

    def __init__(self, path):
        self.path = path
        self.problems = []
        self.var_names = set()
        self.component_names = set()

    def where(self, node, key_path):
        return f"{self.path}:{node.start_mark.line + 1}: {key_path}"

    def problem(self, node, key_path, message):
        self.problems.append((node.start_mark.line, f"{self.where(node, key_path)}: {message}"))

    def raise_problems(self):
        raise GraphError(text for _, text in sorted(self.problems, key=lambda p: p[0]))

    def graph(self, root, overrides):
        top = self.mapping(root, "(top level)", _TOP_KEYS, required=("name", "components"))
        if top is None:
            self.raise_problems()
        name = self.text(top["name"], "name") if "name" in top else None
        if name is not None and not _NAME_RE.match(name):
            self.problem(top["name"], "name", "a graph name starts with a letter and has only "
                         "letters, digits, '_' and '-'")
        description = self.text(top["description"], "description") if "description" in top else ""
        graph_vars = self.vars(top["vars"]) if "vars" in top else {}
        self.var_names = set(graph_vars)
        for key, value in overrides.items():
            if key not in graph_vars:
                declared = ", ".join(graph_vars) or "none"
                self.problems.append((-1, f"{self.path}: --var {key}={value}: the graph "
                                          f"declares no var '{key}' (declared: {declared})"))
            graph_vars[key] = value
        components = self.components(top["components"]) if "components" in top else {}
        start_order = self.start_order(components)
        if self.problems:
            self.raise_problems()
        return Graph(path=self.path, name=name, description=description, vars=graph_vars,
                     components={c.name: c for c, _ in components.values()},
                     start_order=start_order)

    # --- sections -------------------------------------------------------------------------

    def vars(self, node):
        entries = self.mapping(node, "vars", None)
        result = {}
        for key, value_node in (entries or {}).items():
            key_path = f"vars.{key}"
            if not _VAR_NAME_RE.match(key):
                self.problem(value_node, key_path, "a var name is letters, digits and '_'")
            elif key in BUILTIN_VARS:
                self.problem(value_node, key_path,
                             f"'{key}' is set by compose itself and cannot be a var")
            value = self.text(value_node, key_path)
            if value is None:
                continue
            if "${" in value:
                self.problem(value_node, key_path,
                             "var values are not expanded; use ${...} in args or env instead")
            result[key] = value
        return result

    def components(self, node):
        """name -> (ComponentSpec, the node of its depends_on list or None)."""
        entries = self.mapping(node, "components", None)
        if entries is None:
            return {}
        self.component_names = set(entries)  # invalid ones too: no "unknown" for those
        if not entries:
            self.problem(node, "components", "the graph has no components")
        result = {}
        for name, spec_node in entries.items():
            key_path = f"components.{name}"
            if not _NAME_RE.match(name):
                self.problem(spec_node, key_path,
                             "a component name starts with a letter and has only letters, "
                             "digits, '_' and '-'")
            component = self.component(name, spec_node, key_path)
            if component is not None:
                result[name] = component
        return result

    def component(self, name, node, key_path):
        fields = self.mapping(node, key_path, _COMPONENT_KEYS, required=("executable",))
        if fields is None or "executable" not in fields:
            return None
        executable = self.template(fields["executable"], f"{key_path}.executable")
        args = tuple(self.template(item, f"{key_path}.args[{index}]")
                     for index, item in enumerate(self.sequence(fields.get("args"),
                                                                f"{key_path}.args")))
        env = {}
        for env_name, value_node in (self.mapping(fields.get("env"), f"{key_path}.env", None)
                                     or {}).items():
            env[env_name] = self.template(value_node, f"{key_path}.env.{env_name}")
        depends_on = tuple(
            self.text(item, f"{key_path}.depends_on[{index}]")
            for index, item in enumerate(self.sequence(fields.get("depends_on"),
                                                       f"{key_path}.depends_on")))
        ready = self.ready(fields["ready"], f"{key_path}.ready") if "ready" in fields else None
        restart = (self.restart(fields["restart"], f"{key_path}.restart")
                   if "restart" in fields else Restart())
        required = self.boolean(fields.get("required"), f"{key_path}.required")
        exits_graph = self.boolean(fields.get("exits_graph"), f"{key_path}.exits_graph")
        if exits_graph and restart and restart.policy == "always":
            self.problem(fields["exits_graph"], f"{key_path}.exits_graph",
                         "a component that ends the graph cannot have restart policy 'always'")
        stop_timeout_s = DEFAULT_STOP_TIMEOUT_S
        if "stop_timeout_s" in fields:
            stop_timeout_s = self.number(fields["stop_timeout_s"], f"{key_path}.stop_timeout_s",
                                         positive=True)
        if None in (executable, restart, stop_timeout_s) or None in args or None in env.values():
            return None
        spec = ComponentSpec(name=name, executable=executable, args=args, env=env,
                             depends_on=tuple(d for d in depends_on if d is not None),
                             ready=ready, restart=restart, required=bool(required),
                             exits_graph=bool(exits_graph), stop_timeout_s=stop_timeout_s)
        return spec, fields.get("depends_on")

    def ready(self, node, key_path):
        fields = self.mapping(node, key_path, _READY_KEYS, required=("line",))
        if fields is None:
            return None
        line = self.text(fields["line"], f"{key_path}.line") if "line" in fields else None
        timeout_s = DEFAULT_READY_TIMEOUT_S
        if "timeout_s" in fields:
            timeout_s = self.number(fields["timeout_s"], f"{key_path}.timeout_s", positive=True)
        if line is None or timeout_s is None:
            return None
        return Ready(line=line, timeout_s=timeout_s)

    def restart(self, node, key_path):
        fields = self.mapping(node, key_path, _RESTART_KEYS, required=("policy",))
        if fields is None or "policy" not in fields:
            return None
        policy = self.text(fields["policy"], f"{key_path}.policy")
        if policy is not None and policy not in RESTART_POLICIES:
            self.problem(fields["policy"], f"{key_path}.policy",
                         f"'{policy}' is not one of {', '.join(RESTART_POLICIES)}")
            policy = None
        default = Restart()
        backoff_s = (self.number(fields["backoff_s"], f"{key_path}.backoff_s", positive=True)
                     if "backoff_s" in fields else default.backoff_s)
        backoff_max_s = (self.number(fields["backoff_max_s"], f"{key_path}.backoff_max_s",
                                     positive=True)
                         if "backoff_max_s" in fields else max(default.backoff_max_s,
                                                               backoff_s or 0))
        max_retries = (self.integer(fields["max_retries"], f"{key_path}.max_retries")
                       if "max_retries" in fields else default.max_retries)
        if None in (policy, backoff_s, backoff_max_s) or (
                "max_retries" in fields and max_retries is None):
            return None
        if backoff_max_s < backoff_s:
            self.problem(fields["backoff_max_s"], f"{key_path}.backoff_max_s",
                         f"must be at least backoff_s ({backoff_s})")
            return None
        return Restart(policy=policy, backoff_s=backoff_s, backoff_max_s=backoff_max_s,
                       max_retries=max_retries)

    def start_order(self, components):
        """Names in an order where every component comes after its dependencies.

        Reports unknown dependencies and cycles. Ties keep the file order.
        """
        for name, (spec, depends_node) in components.items():
            for index, dependency in enumerate(spec.depends_on):
                key_path = f"components.{name}.depends_on[{index}]"
                if dependency not in self.component_names:
                    self.problem(depends_node.value[index], key_path,
                                 f"unknown component '{dependency}'")
        if self.problems:
            return ()
        order, done, visiting = [], set(), []

        def visit(name):
            if name in done:
                return True
            if name in visiting:
                cycle = visiting[visiting.index(name):] + [name]
                self.problem(components[cycle[0]][1], f"components.{cycle[0]}.depends_on",
                             f"dependency cycle: {' -> '.join(cycle)}")
                return False
            visiting.append(name)
            ok = all(visit(dependency) for dependency in components[name][0].depends_on)
            visiting.pop()
            done.add(name)
            order.append(name)
            return ok

        for name in components:
            if not visit(name):
                break
        return tuple(order)

    # --- typed values ---------------------------------------------------------------------

    def mapping(self, node, key_path, allowed, required=()):
        """key -> value node, or None if node is not a mapping. allowed=None: any key."""
        if node is None:
            return {}
        if not isinstance(node, yaml.MappingNode):
            self.problem(node, key_path, f"expected a mapping, found {_kind(node)}")
            return None
        result = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag == _TAG + "null":
                self.problem(key_node, key_path, "keys must be plain names")
                continue
            key = key_node.value
            child_path = f"{key_path}.{key}" if key_path != "(top level)" else key
            if key in result:
                self.problem(key_node, child_path, "duplicate key")
            elif allowed is not None and key not in allowed:
                self.problem(key_node, child_path,
                             f"unknown key (expected one of {', '.join(allowed)})")
            else:
                result[key] = value_node
        for key in required:
            if key not in result:
                self.problem(node, key_path, f"missing required key '{key}'")
        return result

    def sequence(self, node, key_path):
        if node is None:
            return []
        if not isinstance(node, yaml.SequenceNode):
            self.problem(node, key_path, f"expected a list, found {_kind(node)}")
            return []
        return node.value

    def text(self, node, key_path):
        """Any non-null scalar, as written in the file (so 1e3 stays "1e3")."""
        if not isinstance(node, yaml.ScalarNode) or node.tag == _TAG + "null":
            self.problem(node, key_path, f"expected a string, found {_kind(node)}")
            return None
        return node.value

    def template(self, node, key_path):
        text = self.text(node, key_path)
        if text is None:
            return None
        known = set(BUILTIN_VARS) | self.var_names
        for match in _REFERENCE_RE.finditer(text):
            if match.group(3):
                self.problem(node, key_path, "malformed '${': write ${name}, or $$ for a '$'")
            elif match.group(2) and match.group(2) not in known:
                self.problem(node, key_path,
                             f"unknown variable ${{{match.group(2)}}} "
                             f"(known: {', '.join(sorted(known))})")
        return Template(text, self.where(node, key_path))

    def boolean(self, node, key_path):
        if node is None:
            return False
        if not (isinstance(node, yaml.ScalarNode) and node.tag == _TAG + "bool"):
            self.problem(node, key_path, f"expected true or false, found {_kind(node)}")
            return None
        return _construct(node)

    def number(self, node, key_path, positive):
        if not (isinstance(node, yaml.ScalarNode) and node.tag in (_TAG + "int", _TAG + "float")):
            self.problem(node, key_path, f"expected a number, found {_kind(node)}")
            return None
        value = float(_construct(node))
        if positive and not value > 0:
            self.problem(node, key_path, f"must be greater than 0, not {node.value}")
            return None
        return value

    def integer(self, node, key_path):
        if not (isinstance(node, yaml.ScalarNode) and node.tag == _TAG + "int"):
            self.problem(node, key_path, f"expected a whole number, found {_kind(node)}")
            return None
        value = _construct(node)
        if value < 0:
            self.problem(node, key_path, f"must be 0 or more, not {value}")
            return None
        return value


def _construct(node):
    return yaml.SafeLoader("").construct_object(node)


def _kind(node):
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    kind = node.tag.rsplit(":", 1)[-1] if node.tag.startswith(_TAG) else node.tag
    return "null" if kind == "null" else f"{kind} '{node.value}'"
