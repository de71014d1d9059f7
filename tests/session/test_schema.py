"""The session.yaml check: the compiled validator (fastjsonschema) that every stage runs refuses
exactly what jsonschema, which words the messages, refuses."""

import subprocess
import sys
from importlib import resources

import jsonschema
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from spotcal.core.errors import SessionError
from spotcal.session import load

# What fastjsonschema's code generators implement, and what only annotates. A 2019-09 or 2020-12
# keyword outside these (prefixItems, unevaluatedProperties, dependentRequired, ...) would be skipped
# by the compiled check: a document jsonschema refuses would pass.
IMPLEMENTED = {
    "type", "enum", "const", "properties", "additionalProperties", "patternProperties", "required",
    "propertyNames", "dependencies", "minProperties", "maxProperties", "items", "additionalItems",
    "contains", "minItems", "maxItems", "uniqueItems", "minimum", "maximum", "exclusiveMinimum",
    "exclusiveMaximum", "multipleOf", "pattern", "minLength", "maxLength", "allOf", "anyOf", "oneOf",
    "not", "if", "then", "else", "$ref", "format",
}  # fmt: skip
ANNOTATIONS = {"$schema", "$id", "$comment", "title", "description", "default", "examples", "$defs", "definitions"}
SUBSCHEMA_MAPS = ("properties", "patternProperties", "$defs", "definitions", "dependencies")
SUBSCHEMA_LISTS = ("allOf", "anyOf", "oneOf")


def keywords(schema) -> set[str]:
    """Every keyword used anywhere in ``schema``."""
    if not isinstance(schema, dict):
        return set()
    found = set(schema)
    for key, value in schema.items():
        if key in SUBSCHEMA_MAPS:
            found |= {k for sub in value.values() for k in keywords(sub)}
        elif key in SUBSCHEMA_LISTS:
            found |= {k for sub in value for k in keywords(sub)}
        elif key in ("items", "additionalProperties", "additionalItems", "contains", "not", "if", "then", "else"):
            found |= keywords(value)
    return found


def test_the_schema_read_by_libyaml_is_the_pure_python_parsers():
    text = (resources.files("spotcal.session") / "session.schema.yaml").read_text()
    assert load._schema() == yaml.safe_load(text)


def test_every_keyword_of_the_schema_is_one_the_compiled_check_implements():
    assert keywords(load._schema()) - IMPLEMENTED - ANNOTATIONS == set()


def _resolve(schema: dict, root: dict) -> dict:
    while "$ref" in schema:
        schema = root["$defs"][schema["$ref"].removeprefix("#/$defs/")]
    return schema


JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-3, 3000),
    st.floats(-1e3, 1e3, allow_nan=False),
    st.text("ab-_ /1", max_size=4),
    st.lists(st.integers(-2, 400), max_size=6),
)


def valid(schema: dict, root: dict):
    """Documents ``schema`` allows, built from its own types, enums, bounds and lengths."""
    schema = _resolve(schema, root)
    if "const" in schema or "enum" in schema:
        return st.sampled_from([schema["const"]] if "const" in schema else schema["enum"])
    kind = schema.get("type")
    if kind == "object" and "properties" in schema:
        values = {k: valid(v, root) for k, v in schema["properties"].items()}
        required = {k: values.pop(k) for k in schema.get("required", [])}
        return st.fixed_dictionaries(required, optional=values)
    if kind == "object":
        return st.dictionaries(st.text("abc", max_size=3), JUNK, max_size=2)
    if kind == "array":
        least = schema.get("minItems", 0)
        return st.lists(valid(schema["items"], root), min_size=least, max_size=schema.get("maxItems", least + 3))
    low = schema.get("minimum", schema.get("exclusiveMinimum", -50))
    low += int("exclusiveMinimum" in schema)
    if kind == "integer":
        return st.integers(low, low + 500)
    if kind == "number":
        return st.one_of(st.integers(low, low + 500), st.floats(low, low + 500))
    if kind == "boolean":
        return st.booleans()
    if "pattern" in schema:
        return st.from_regex(schema["pattern"], fullmatch=True)
    return st.text("abc_ -", max_size=5)


def paths(doc, prefix=()):
    yield prefix
    if isinstance(doc, dict):
        for key, value in doc.items():
            yield from paths(value, (*prefix, key))
    elif isinstance(doc, list):
        for i, value in enumerate(doc):
            yield from paths(value, (*prefix, i))


def replaced(doc, path, value):
    if not path:
        return value
    copy = dict(doc) if isinstance(doc, dict) else list(doc)
    copy[path[0]] = replaced(doc[path[0]], path[1:], value)
    return copy


SCHEMA = load._schema()


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_the_compiled_check_refuses_exactly_what_jsonschema_refuses(data):
    """Valid documents, and valid documents with one value (or an added key) made wrong."""
    doc = data.draw(valid(SCHEMA, SCHEMA))
    change = data.draw(st.sampled_from(["none", "value", "key"]))
    if change != "none":
        where = data.draw(st.sampled_from([p for p in paths(doc) if p]))
        parent = where[:-1] if change == "key" else where
        target = doc
        for step in parent:
            target = target[step]
        if change == "value":
            doc = replaced(doc, where, data.draw(JUNK))
        elif isinstance(target, dict):
            doc = replaced(doc, parent, {**target, data.draw(st.sampled_from(["exposure", "Kind"])): 1})
    by_jsonschema = jsonschema.Draft202012Validator(SCHEMA).is_valid(doc)
    try:
        load._schema_check()(doc)
        compiled = True
    except Exception:
        compiled = False
    assert compiled == by_jsonschema


@pytest.mark.parametrize(
    "doc, message",
    [
        ({"exposure": 3}, r"\(top level\): Additional properties are not allowed \('exposure' was unexpected\)"),
        ({"detection": {"max_count": "many"}}, r"detection/max_count: 'many' is not of type 'integer'"),
        ({"camera": {"dist": [0, 0, 0]}}, r"camera/dist: \[0, 0, 0\] is too short"),
    ],
)
def test_a_refused_document_gets_jsonschemas_message(tmp_path, doc, message):
    with pytest.raises(SessionError, match=message):
        load.validate_session_yaml({"format": "spotcal-session/1", **doc}, tmp_path / "session.yaml")


def test_checking_a_session_never_imports_jsonschema():
    code = (
        "import sys; from spotcal.session.load import validate_session_yaml as v; "
        "v({'format': 'spotcal-session/1', 'camera': {'width': 64}}, 'x'); print('jsonschema' in sys.modules)"
    )
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout == "False\n"
