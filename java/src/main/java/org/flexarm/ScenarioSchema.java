package org.flexarm;

import com.fasterxml.jackson.databind.JsonNode;
import com.fasterxml.jackson.databind.node.JsonNodeFactory;
import com.fasterxml.jackson.databind.node.ObjectNode;
import com.fasterxml.jackson.databind.node.POJONode;

import java.math.BigInteger;
import java.util.ArrayList;
import java.util.Collections;
import java.util.List;
import java.util.Map;
import java.util.regex.Pattern;

/**
 * The structure of a scenario as {@code scenario.schema.json} states it: sections, keys, types,
 * defaults, list lengths, and which keys belong to the core profile ({@code "x-profile": "core"}
 * on the key or on its section).
 *
 * <p>This implementation runs the one-joint profile. A core key is accepted only when it holds
 * exactly its default value; any other value is refused with {@link #PROFILE_RULE}. Nothing here
 * names a key: a key the schema adds later is handled the same way without a change to this class.
 *
 * <p>Ranges and cross-field rules of the one-joint profile are enforced by the scenario records;
 * this class enforces the ranges and enums of the core keys, so that an impossible value (a
 * negative friction, an unknown kind) is reported as such rather than as unsupported.
 */
final class ScenarioSchema {
    /** The rule of a core key that does not hold its default. */
    static final String PROFILE_RULE =
            "supported by the C++ and Python implementations only (this one runs the one-joint profile)";

    /** 2^53: the largest integer magnitude a scenario may hold (every such integer is an exact double). */
    static final BigInteger MAX_INTEGER = BigInteger.ONE.shiftLeft(53);

    private final JsonNode schema;

    ScenarioSchema(JsonNode schema) {
        if (schema == null || !schema.path("properties").isObject()) {
            throw new IllegalArgumentException("a scenario schema has top-level properties");
        }
        this.schema = schema;
    }

    /** Whether {@code name} is a section (a table of keys) of the schema. */
    /**
     * The rule of an unknown key, with the closest known key as the Python tool words it: for a
     * key of a known section the closest of that section's keys, else the closest of every dotted
     * key and top-level key (and, for a key without a dot, the section names).
     */
    String unknownKeyRule(String key) {
        JsonNode properties = schema.get("properties");
        int dot = key.indexOf('.');
        if (dot >= 0 && isSection(key.substring(0, dot))) {
            String section = key.substring(0, dot);
            List<String> keys = new ArrayList<>();
            properties.get(section).get("properties").fieldNames().forEachRemaining(keys::add);
            return "unknown key" + Suggest.closest(key.substring(dot + 1), keys)
                    .map(c -> " (did you mean " + section + "." + c + "?)").orElse("");
        }
        List<String> names = new ArrayList<>();
        List<String> sections = new ArrayList<>();
        properties.fieldNames().forEachRemaining(name -> {
            if (isSection(name)) {
                sections.add(name);
                properties.get(name).get("properties").fieldNames().forEachRemaining(k -> names.add(name + "." + k));
            } else {
                names.add(name);
            }
        });
        if (dot < 0) {
            names.addAll(sections);
        }
        return "unknown key" + Suggest.didYouMean(key, names);
    }

    boolean isSection(String name) {
        return "object".equals(schema.get("properties").path(name).path("type").asText());
    }

    /** Whether {@code name} is a top-level key that holds a value (name, description). */
    boolean isTopLevelValue(String name) {
        JsonNode prop = schema.get("properties").get(name);
        return prop != null && !isSection(name);
    }

    /** The names of the sections, in schema order. */
    List<String> sections() {
        List<String> out = new ArrayList<>();
        for (Map.Entry<String, JsonNode> e : schema.get("properties").properties()) {
            if (isSection(e.getKey())) {
                out.add(e.getKey());
            }
        }
        return out;
    }

    /** Every dotted key marked core (on itself or on its section), in schema order. */
    List<String> coreKeys() {
        List<String> out = new ArrayList<>();
        for (Map.Entry<String, JsonNode> e : schema.get("properties").properties()) {
            JsonNode prop = e.getValue();
            if (isSection(e.getKey())) {
                for (Map.Entry<String, JsonNode> p : prop.get("properties").properties()) {
                    if (isCore(prop) || isCore(p.getValue())) {
                        out.add(e.getKey() + "." + p.getKey());
                    }
                }
            } else if (isCore(prop)) {
                out.add(e.getKey());
            }
        }
        return Collections.unmodifiableList(out);
    }

    /** The dotted keys of one section that belong to the one-joint profile (not core), in schema order. */
    List<String> profileKeys(String section) {
        List<String> out = new ArrayList<>();
        JsonNode prop = schema.get("properties").path(section);
        if (isSection(section) && !isCore(prop)) {
            for (Map.Entry<String, JsonNode> p : prop.get("properties").properties()) {
                if (!isCore(p.getValue())) {
                    out.add(section + "." + p.getKey());
                }
            }
        }
        return out;
    }

    /** The schema entry of a dotted key ({@code plant.stiffness} or {@code name}), or null. */
    JsonNode property(String dotted) {
        int dot = dotted.indexOf('.');
        JsonNode top = schema.get("properties");
        if (dot < 0) {
            return top.get(dotted);
        }
        return top.path(dotted.substring(0, dot)).path("properties").get(dotted.substring(dot + 1));
    }

    /** The defaults of every key, sections as tables (a fresh tree). */
    ObjectNode defaults() {
        ObjectNode out = JsonNodeFactory.instance.objectNode();
        for (Map.Entry<String, JsonNode> e : schema.get("properties").properties()) {
            JsonNode prop = e.getValue();
            if (isSection(e.getKey())) {
                ObjectNode section = out.putObject(e.getKey());
                for (Map.Entry<String, JsonNode> p : prop.get("properties").properties()) {
                    section.set(p.getKey(), requireDefault(e.getKey() + "." + p.getKey(), p.getValue()));
                }
            } else {
                out.set(e.getKey(), requireDefault(e.getKey(), prop));
            }
        }
        return out;
    }

    private static JsonNode requireDefault(String key, JsonNode prop) {
        JsonNode d = prop.get("default");
        if (d == null) {
            throw new IllegalStateException("the schema gives no default for " + key);
        }
        return d.deepCopy();
    }

    private static boolean isCore(JsonNode prop) {
        return "core".equals(prop.path("x-profile").asText());
    }

    // ---------------------------------------------------------------- checking a tree

    /**
     * Checks a scenario tree: unknown keys, types, list lengths, finite numbers, integer
     * magnitudes, and the profile of core keys. The first failure is thrown.
     *
     * @throws ScenarioException naming the dotted key
     */
    void check(JsonNode tree) {
        if (tree == null || !tree.isObject()) {
            throw new ScenarioException("scenario", "must be a table of scenario keys");
        }
        JsonNode properties = schema.get("properties");
        for (Map.Entry<String, JsonNode> e : tree.properties()) {
            if (!properties.has(e.getKey())) {
                throw new ScenarioException(e.getKey(), unknownKeyRule(e.getKey()));
            }
        }
        for (Map.Entry<String, JsonNode> e : tree.properties()) {
            JsonNode prop = properties.get(e.getKey());
            if (isSection(e.getKey())) {
                checkSection(e.getKey(), prop, e.getValue());
            } else {
                checkValue(e.getKey(), prop, e.getValue(), isCore(prop));
            }
        }
    }

    private void checkSection(String key, JsonNode prop, JsonNode value) {
        if (!value.isObject()) {
            throw new ScenarioException(key, "must be a table", "got " + describe(value));
        }
        JsonNode properties = prop.get("properties");
        for (Map.Entry<String, JsonNode> e : value.properties()) {
            if (!properties.has(e.getKey())) {
                throw new ScenarioException(key + "." + e.getKey(), unknownKeyRule(key + "." + e.getKey()));
            }
        }
        boolean coreSection = isCore(prop);
        for (Map.Entry<String, JsonNode> e : value.properties()) {
            JsonNode p = properties.get(e.getKey());
            checkValue(key + "." + e.getKey(), p, e.getValue(), coreSection || isCore(p));
        }
    }

    private void checkValue(String key, JsonNode prop, JsonNode value, boolean core) {
        List<String> types = types(prop);
        if (types.size() == 1) {
            checkType(key, types.get(0), prop, value);
        } else {
            checkEither(key, types, prop, value);
        }
        if (core) {
            checkCoreRange(key, prop, value);
            if (!sameValue(value, prop.get("default"))) {
                throw new ScenarioException(key, PROFILE_RULE);
            }
        }
    }

    private static List<String> types(JsonNode prop) {
        JsonNode type = prop.get("type");
        List<String> out = new ArrayList<>();
        if (type != null && type.isArray()) {
            type.forEach(t -> out.add(t.asText()));
        } else if (type != null) {
            out.add(type.asText());
        }
        if (out.isEmpty()) {
            throw new IllegalStateException("the schema gives no type for " + prop);
        }
        return out;
    }

    private void checkType(String key, String type, JsonNode prop, JsonNode value) {
        switch (type) {
            case "number" -> checkNumber(key, value);
            case "integer" -> checkInteger(key, value);
            case "string" -> checkString(key, prop, value);
            case "array" -> checkArray(key, prop, value);
            default -> throw new IllegalStateException("schema type not handled: " + type + " at " + key);
        }
    }

    /**
     * A key of several types: today ["number", "string"], the string being one of
     * {@code x-string-values} (for example "plant"). A string outside them, or a value of no listed
     * type, is an error naming every accepted form.
     */
    private void checkEither(String key, List<String> types, JsonNode prop, JsonNode value) {
        List<String> forms = new ArrayList<>();
        for (String t : types) {
            if (t.equals("string") && prop.has("x-string-values")) {
                prop.get("x-string-values").forEach(s -> forms.add("\"" + s.asText() + "\""));
            } else {
                forms.add(article(t));
            }
        }
        String rule = "must be " + String.join(" or ", forms);
        if (value.isTextual() && types.contains("string")) {
            JsonNode allowed = prop.get("x-string-values");
            if (allowed != null) {
                for (JsonNode s : allowed) {
                    if (s.asText().equals(value.textValue())) {
                        return;
                    }
                }
                throw new ScenarioException(key, rule, "got " + describe(value));
            }
            checkString(key, prop, value);
            return;
        }
        if (value.isNumber() && (types.contains("number") || types.contains("integer"))) {
            checkType(key, types.contains("number") ? "number" : "integer", prop, value);
            return;
        }
        throw new ScenarioException(key, rule, "got " + describe(value));
    }

    private static String article(String type) {
        return switch (type) {
            case "integer" -> "an integer";
            case "array" -> "a list";
            case "object" -> "a table";
            default -> "a " + type;
        };
    }

    private static void checkNumber(String key, JsonNode value) {
        if (!value.isNumber()) {
            throw new ScenarioException(key, "must be a number", "got " + describe(value));
        }
        checkMagnitude(key, value, "");
    }

    /** Finite, and an integer literal no larger than 2^53 in magnitude. */
    private static void checkMagnitude(String key, JsonNode value, String where) {
        if (value.isIntegralNumber()) {
            if (value.bigIntegerValue().abs().compareTo(MAX_INTEGER) > 0) {
                throw new ScenarioException(key, "must be an integer of magnitude at most 2^53",
                        where + "got " + value.bigIntegerValue());
            }
        } else if (!Double.isFinite(value.doubleValue())) {
            throw new ScenarioException(key, "must be a finite number", where + "got " + describe(value));
        }
    }

    private static void checkInteger(String key, JsonNode value) {
        if (!value.isNumber()) {
            throw new ScenarioException(key, "must be an integer", "got " + describe(value));
        }
        checkMagnitude(key, value, "");
        if (!value.isIntegralNumber()) {
            double d = value.doubleValue();
            if (d != Math.rint(d)) {
                throw new ScenarioException(key, "must be a whole number", "got " + describe(value));
            }
            if (Math.abs(d) > 0x1p53) {
                throw new ScenarioException(key, "must be an integer of magnitude at most 2^53",
                        "got " + describe(value));
            }
        }
    }

    private static void checkString(String key, JsonNode prop, JsonNode value) {
        if (!value.isTextual()) {
            throw new ScenarioException(key, "must be a string", "got " + describe(value));
        }
        JsonNode allowed = prop.get("enum");
        if (allowed != null) {
            List<String> names = new ArrayList<>();
            for (JsonNode s : allowed) {
                if (s.asText().equals(value.textValue())) {
                    return;
                }
                names.add(s.asText());
            }
            throw new ScenarioException(key, "must be one of " + String.join(", ", names), "got " + describe(value));
        }
        JsonNode pattern = prop.get("pattern");
        if (pattern != null && !Pattern.compile(pattern.asText()).matcher(value.textValue()).find()) {
            throw new ScenarioException(key, "must match " + pattern.asText(), "got " + describe(value));
        }
    }

    private static void checkArray(String key, JsonNode prop, JsonNode value) {
        if (!value.isArray()) {
            throw new ScenarioException(key, "must be a list of numbers", "got " + describe(value));
        }
        for (int i = 0; i < value.size(); i++) {
            JsonNode item = value.get(i);
            if (!item.isNumber()) {
                throw new ScenarioException(key, "must be a list of numbers", "entry " + i + " is " + describe(item));
            }
            checkMagnitude(key, item, "entry " + i + ": ");
        }
        int min = prop.path("minItems").asInt(0);
        int max = prop.path("maxItems").asInt(Integer.MAX_VALUE);
        int n = value.size();
        if (min == max && n != min) {
            throw new ScenarioException(key, "must have " + min + " entries", "got " + n);
        }
        if (n < min) {
            throw new ScenarioException(key, "must have at least " + min + " entries", "got " + n);
        }
        if (n > max) {
            throw new ScenarioException(key, "must have at most " + max + " entries", "got " + n);
        }
    }

    /** The schema's bounds of a core key (numbers only; a string value has no range). */
    private static void checkCoreRange(String key, JsonNode prop, JsonNode value) {
        if (!value.isNumber()) {
            return;
        }
        double v = value.doubleValue();
        JsonNode exclusive = prop.get("exclusiveMinimum");
        if (exclusive != null && !(v > exclusive.doubleValue())) {
            throw new ScenarioException(key, "must be > " + Checks.fmt(exclusive.doubleValue()), "got " + describe(value));
        }
        JsonNode minimum = prop.get("minimum");
        if (minimum != null && !(v >= minimum.doubleValue())) {
            throw new ScenarioException(key, "must be >= " + Checks.fmt(minimum.doubleValue()), "got " + describe(value));
        }
        JsonNode maximum = prop.get("maximum");
        if (maximum != null && !(v <= maximum.doubleValue())) {
            throw new ScenarioException(key, "must be <= " + Checks.fmt(maximum.doubleValue()), "got " + describe(value));
        }
    }

    /** Equal as scenario values: numbers by value (0 equals 0.0), lists entry by entry, else exactly. */
    static boolean sameValue(JsonNode a, JsonNode b) {
        if (a == null || b == null) {
            return a == b;
        }
        if (a.isNumber() && b.isNumber()) {
            return a.doubleValue() == b.doubleValue();
        }
        if (a.isArray() && b.isArray()) {
            if (a.size() != b.size()) {
                return false;
            }
            for (int i = 0; i < a.size(); i++) {
                if (!sameValue(a.get(i), b.get(i))) {
                    return false;
                }
            }
            return true;
        }
        return a.equals(b);
    }

    /** A value as it appears in a message: strings in single quotes, tables as "a table". */
    static String describe(JsonNode value) {
        String text;
        if (value.isObject()) {
            return "a table";
        } else if (value.isPojo()) {
            text = "a TOML date or time " + ((POJONode) value).getPojo();
        } else if (value.isTextual()) {
            text = "'" + value.textValue() + "'";
        } else if (value.isBigDecimal() && !Double.isFinite(value.doubleValue())) {
            text = value.decimalValue().toString(); // the literal, e.g. 1E+400
        } else if (value.isNumber() && !value.isIntegralNumber()) {
            text = Checks.fmt(value.doubleValue());
        } else {
            text = value.toString();
        }
        return text.length() > 60 ? text.substring(0, 57) + "..." : text;
    }
}
