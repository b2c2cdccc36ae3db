"""Hostile and malformed model files, each with the words its one-line error must hold.

``MODEL_CASES``: ``(id, format, text, words)``. Each is read by ``load_model`` (a
``ModelError`` naming the fault, at most ``MAX_MESSAGE`` characters) and by
``manip validate`` (exit 2, one line on stderr, no traceback).
"""

from __future__ import annotations

from model_texts import GOOD

GOOD_YAML = """\
format_version: 1
name: pendulum-pair
bodies: [a, b]
joints:
  - name: j1
    type: revolute
    parent: ground
    child: a
    axis: [0, 0, 1]
    active: true
  - name: j2
    type: revolute
    parent: a
    child: b
    origin: {xyz: [1, 0, 0]}
    axis: [0, 0, 1]
task:
  body: b
  point: [1, 0, 0]
  components: [vx, vy]
"""


def _t(old: str, new: str) -> str:
    assert old in GOOD, old
    return GOOD.replace(old, new, 1)


def _y(old: str, new: str) -> str:
    assert old in GOOD_YAML, old
    return GOOD_YAML.replace(old, new, 1)


_BOMB = "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [" + ", ".join([f"*{chr(97 + i)}"] * 10) + "]\n"
    for i in range(9))

MODEL_CASES: list[tuple[str, str, str, tuple[str, ...]]] = [
    # --- syntax and the top level
    ("toml-syntax", "toml", GOOD + "this is not toml\n", ("invalid TOML",)),
    ("toml-unterminated-string", "toml", 'name = "x\n', ("invalid TOML",)),
    ("toml-duplicate-key", "toml", _t('name = "pendulum-pair"', 'name = "a"\nname = "b"'),
     ("invalid TOML",)),
    ("toml-empty", "toml", "", ("format_version: missing",)),
    ("toml-only-comment", "toml", "# nothing\n", ("format_version",)),
    ("yaml-syntax", "yaml", "a: [1, 2\n", ("invalid YAML",)),
    ("yaml-tabs", "yaml", "a:\n\t- 1\n", ("invalid YAML",)),
    ("yaml-empty", "yaml", "", ("top level", "empty document")),
    ("yaml-list-top", "yaml", "- 1\n- 2\n", ("top level", "a list of 2 entries")),
    ("yaml-scalar-top", "yaml", "42\n", ("top level", "the integer 42")),
    ("yaml-duplicate-key", "yaml", _y("name: pendulum-pair", "name: a\nname: b"),
     ("duplicate key 'name'", "line 2")),
    ("yaml-python-tag", "yaml", "!!python/object/apply:os.system ['echo hi']\n",
     ("invalid YAML",)),
    ("yaml-unknown-tag", "yaml", "format_version: !weird 1\n", ("invalid YAML",)),
    ("yaml-two-documents", "yaml", GOOD_YAML + "---\na: 1\n", ("invalid YAML",)),
    ("unknown-top-key", "toml", _t("format_version = 1", "format_version = 1\nbodys = []"),
     ("unknown key 'bodys'",)),
    # --- format_version
    ("version-missing", "toml", GOOD.replace("format_version = 1\n", ""), ("missing",)),
    ("version-float", "toml", _t("format_version = 1", "format_version = 1.0"),
     ("expected the integer 1", "1.0")),
    ("version-string", "toml", _t("format_version = 1", 'format_version = "1"'),
     ("expected the integer 1", "the string '1'")),
    ("version-bool", "toml", _t("format_version = 1", "format_version = true"),
     ("expected the integer 1", "boolean")),
    ("version-2", "toml", _t("format_version = 1", "format_version = 2"),
     ("unsupported version 2",)),
    ("version-huge", "toml", _t("format_version = 1", "format_version = " + "9" * 400),
     ("unsupported version", "digits")),
    ("yaml-version-float", "yaml", _y("format_version: 1", "format_version: 1.0"),
     ("expected the integer 1",)),
    # --- resource limits
    ("toml-deep-arrays", "toml", GOOD + "\n[x]\nv = " + "[" * 3000 + "]" * 3000 + "\n",
     ("nested deeper than 32",)),
    ("toml-deep-inline-tables", "toml", "a = " + "{b = " * 2000 + "1" + "}" * 2000 + "\n",
     ("nested deeper than 32",)),
    ("yaml-deep-flow", "yaml", "a: " + "[" * 3000 + "]" * 3000 + "\n", ("nested deeper than 32",)),
    ("yaml-deep-block", "yaml", "".join("  " * i + "a:\n" for i in range(200)) + "  " * 200
     + "x\n", ("nested deeper than 32",)),
    ("yaml-deep-mixed", "yaml", "a: " + "{b: [" * 1000 + "1" + "]}" * 1000 + "\n",
     ("nested deeper than 32",)),
    ("yaml-alias-bomb", "yaml", "format_version: 1\n" + _BOMB + "task: *j\n", ("alias",)),
    ("yaml-alias-bomb-in-key", "yaml", "format_version: 1\n" + _BOMB + "? *j\n: 1\n",
     ("alias",)),
    ("yaml-recursive-alias", "yaml", "format_version: 1\nbodies: &b [a, *b]\n", ("recursive",)),
    ("yaml-recursive-mapping", "yaml", "format_version: 1\ntask: &t {body: *t}\n",
     ("recursive",)),
    ("huge-name", "toml", _t('parent = "a"', 'parent = "' + "x" * 2_000_000 + '"'),
     ("unknown body", "joints[1].parent")),
    ("huge-key", "toml", _t("format_version = 1", "format_version = 1\n" + "k" * 500_000 + " = 1"),
     ("unknown key",)),
    ("many-bodies-listed", "toml", _t('bodies = ["a", "b"]', "bodies = [" + ", ".join(
        f'"b{i}"' for i in range(3000)) + ', "a", "b"]').replace('body = "b"', 'body = "zz"'),
     ("unknown body 'zz'", "more)")),
    # --- numbers
    ("xyz-1e300", "toml", _t("xyz = [1, 0, 0]", "xyz = [1e300, 0, 0]"),
     ("m.toml:18", "joints[1].origin.xyz", "too large for a length")),
    ("xyz-negative-huge", "toml", _t("xyz = [1, 0, 0]", "xyz = [0, -1e13, 0]"),
     ("entry 1", "too large")),
    ("xyz-inf", "toml", _t("xyz = [1, 0, 0]", "xyz = [inf, 0, 0]"),
     ("joints[1].origin.xyz", "finite")),
    ("xyz-nan", "toml", _t("xyz = [1, 0, 0]", "xyz = [nan, 0, 0]"), ("finite",)),
    ("xyz-bigint", "toml", _t("xyz = [1, 0, 0]", "xyz = [" + "9" * 400 + ", 0, 0]"),
     ("too large for a float",)),
    ("xyz-string", "toml", _t("xyz = [1, 0, 0]", 'xyz = ["1", 0, 0]'),
     ("the string '1'", "without quotes")),
    ("xyz-bool", "toml", _t("xyz = [1, 0, 0]", "xyz = [true, 0, 0]"), ("boolean",)),
    ("xyz-two-entries", "toml", _t("xyz = [1, 0, 0]", "xyz = [1, 0]"), ("got 2 entries",)),
    ("xyz-table", "toml", _t("xyz = [1, 0, 0]", "xyz = { a = 1 }"), ("a table",)),
    ("rpy-huge", "toml", _t("xyz = [1, 0, 0]", "xyz = [1, 0, 0], rpy = [0, 0, 1e20]"),
     ("joints[1].origin.rpy", "angle")),
    ("task-point-huge", "toml", _t("point = [1, 0, 0]", "point = [1, 2e12, 0]"),
     ("task.point", "too large")),
    ("axis-zero", "toml", _t("axis = [0, 0, 1]\nactive", "axis = [0, 0, 0]\nactive"),
     ("non-zero length",)),
    ("axis-tiny", "toml", _t("axis = [0, 0, 1]\nactive", "axis = [0, 0, 1e-300]\nactive"),
     ("non-zero length",)),
    ("axis-inf", "toml", _t("axis = [0, 0, 1]\nactive", "axis = [0, 0, inf]\nactive"),
     ("finite",)),
    ("yaml-exponent-string", "yaml", _y("xyz: [1, 0, 0]", "xyz: [1e0, 0, 0]"),
     ("YAML 1.1", "1.0e+0")),
    ("yaml-null-entry", "yaml", _y("xyz: [1, 0, 0]", "xyz: [~, 0, 0]"), ("null",)),
    ("yaml-xyz-1e300", "yaml", _y("xyz: [1, 0, 0]", "xyz: [1.0e+300, 0, 0]"),
     ("m.yaml:", "too large for a length")),
    # --- expressions over [parameters] (docs/models.md, "Parameters"): never evaluated
    # by Python, each refused at its key and line
    ("expr-import", "toml", _t("xyz = [1, 0, 0]", "xyz = [\"__import__('os')\", 0, 0]"),
     ("m.toml:18", "joints[1].origin.xyz", "unknown function '__import__'")),
    ("expr-import-call-chain", "toml",
     _t("xyz = [1, 0, 0]", "xyz = [\"__import__('os').system('true')\", 0, 0]"),
     ("m.toml:18", "only the functions")),
    ("expr-attribute", "toml", _t("xyz = [1, 0, 0]", 'xyz = ["(1).real", 0, 0]'),
     ("m.toml:18", "joints[1].origin.xyz", "attribute access")),
    ("expr-dunder", "toml", _t("xyz = [1, 0, 0]", 'xyz = ["().__class__", 0, 0]'),
     ("m.toml:18", "attribute access")),
    ("expr-lambda", "toml", _t("xyz = [1, 0, 0]", 'xyz = ["(lambda: 1)()", 0, 0]'),
     ("m.toml:18", "only the functions")),
    ("expr-comprehension", "toml", _t("xyz = [1, 0, 0]", 'xyz = ["[x for x in ()]", 0, 0]'),
     ("m.toml:18", "comprehension")),
    ("expr-huge-exponent", "toml", _t("xyz = [1, 0, 0]", 'xyz = ["9**9**9", 0, 0]'),
     ("m.toml:18", "overflows")),
    ("expr-nested-parentheses", "toml",
     _t("xyz = [1, 0, 0]", 'xyz = ["' + "(" * 240 + "1" + ")" * 240 + '", 0, 0]'),
     ("m.toml:18", "joints[1].origin.xyz")),
    ("expr-deep-calls", "toml",
     _t("xyz = [1, 0, 0]", 'xyz = ["' + "sin(" * 60 + "1" + ")" * 60 + '", 0, 0]'),
     ("m.toml:18", "nested deeper than 32")),
    ("expr-long", "toml", _t("xyz = [1, 0, 0]", 'xyz = ["' + "1+" * 100_000 + '1", 0, 0]'),
     ("m.toml:18", "characters long")),
    ("expr-unknown-name", "toml", _t("xyz = [1, 0, 0]", 'xyz = ["lenght * 2", 0, 0]'),
     ("m.toml:18", "unknown parameter 'lenght'", "declares no [parameters]")),
    ("expr-division-by-zero", "toml", _t("xyz = [1, 0, 0]", 'xyz = ["1 / (2 - 2)", 0, 0]'),
     ("m.toml:18", "division by zero")),
    ("expr-too-large", "toml", _t("xyz = [1, 0, 0]", 'xyz = ["1e200 * 1e200", 0, 0]'),
     ("m.toml:18", "not a finite number")),
    ("expr-null-byte", "toml", _t("xyz = [1, 0, 0]", 'xyz = ["1\\u0000", 0, 0]'),
     ("m.toml:18", "not a valid expression")),
    ("parameters-not-table", "toml", _t('bodies = ["a", "b"]', 'parameters = 3\nbodies = ["a", "b"]'),
     ("m.toml:3", "parameters", "expected a table")),
    ("parameters-bad-name", "toml", _t('bodies = ["a", "b"]',
                                       'bodies = ["a", "b"]\n[parameters]\n"a b" = 1\n'
                                       '[dummy]').replace("\n[dummy]", ""),
     ("parameters", "a parameter name")),
    ("parameters-expression-value", "yaml",
     _y("bodies: [a, b]", "parameters: {l: __import__('os')}\nbodies: [a, b]"),
     ("m.yaml:3", "parameters.l", "a parameter's value is a number")),
    ("yaml-expr-unknown", "yaml", _y("xyz: [1, 0, 0]", "xyz: [l * 2, 0, 0]"),
     ("m.yaml:15", "unknown parameter 'l'")),
    # --- structure
    ("bodies-not-list", "toml", _t('bodies = ["a", "b"]', 'bodies = "a"'), ("list of body names",)),
    ("bodies-duplicate", "toml", _t('bodies = ["a", "b"]', 'bodies = ["a", "a", "b"]'),
     ("duplicate body name 'a'",)),
    ("bodies-ground", "toml", _t('bodies = ["a", "b"]', 'bodies = ["a", "b", "ground"]'),
     ("ground",)),
    ("bodies-empty-name", "toml", _t('bodies = ["a", "b"]', 'bodies = ["a", "", "b"]'),
     ("non-empty strings",)),
    ("joints-not-list", "toml", GOOD.replace("[[joints]]", "[joints]", 1).replace(
        "[[joints]]", "[jointz]"), ("joints",)),
    ("joint-unknown-type", "toml", _t('type = "revolute"', 'type = "revolve"'),
     ("unknown joint type 'revolve'", "did you mean")),
    ("joint-unknown-key", "toml", _t('name = "j1"', 'name = "j1"\naxes = [0, 0, 1]'),
     ("unknown key 'axes'",)),
    ("joint-unknown-parent", "toml", _t('parent = "a"', 'parent = "c"'), ("unknown body 'c'",)),
    ("joint-duplicate-name", "toml", _t('name = "j2"', 'name = "j1"'), ("duplicate name 'j1'",)),
    ("joint-name-number", "toml", _t('name = "j2"', "name = 2"), ("non-empty string",)),
    ("joint-active-string", "toml", _t("active = true", 'active = "yes"'),
     ("true or false",)),
    ("joint-self-loop", "toml", _t('parent = "a"', 'parent = "b"'), ("same",)),
    ("body-without-joint", "toml", _t('bodies = ["a", "b"]', 'bodies = ["a", "b", "c"]'),
     ("not the child of any joint",)),
    ("task-missing", "toml", GOOD.split("[task]")[0], ("task", "missing")),
    ("task-unknown-component", "toml", _t('components = ["vx", "vy"]',
                                          'components = ["vx", "vq"]'),
     ("unknown component 'vq'",)),
    ("task-components-string", "toml", _t('components = ["vx", "vy"]', 'components = "vx"'),
     ("list of component names",)),
    ("task-unknown-body", "toml", _t('body = "b"', 'body = "q"'), ("unknown body 'q'",)),
    ("active-unknown-joint", "toml", _t("format_version = 1", 'format_version = 1\nactive = ["j9"]'),
     ("unknown joint 'j9'",)),
    ("active-twice", "toml", _t("format_version = 1", 'format_version = 1\nactive = ["j1", "j1"]'),
     ("listed twice",)),
    ("contact-unknown-type", "toml", GOOD + '\n[[contacts]]\nname = "c"\ntype = "pointy"\n'
     'parent = "a"\nchild = "b"\npoint = [0, 0, 0]\n', ("unknown contact type 'pointy'",)),
    ("contact-mu-huge", "toml", GOOD + '\n[[contacts]]\nname = "c"\ntype = "point_with_friction"\n'
     'parent = "a"\nchild = "b"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\nmu = 1e300\n',
     ("contacts[0].mu", "too large")),
    ("contact-mu-negative", "toml", GOOD + '\n[[contacts]]\nname = "c"\n'
     'type = "point_with_friction"\nparent = "a"\nchild = "b"\npoint = [0, 0, 0]\n'
     'normal = [0, 0, 1]\nmu = -1\n', ("non-negative",)),
    ("contact-basis-bomb", "yaml", "format_version: 1\n" + _BOMB
     + "contacts: [{motion_basis: *j}]\n", ("alias",)),
]
