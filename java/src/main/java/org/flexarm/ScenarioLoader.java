package org.flexarm;

import com.fasterxml.jackson.core.JacksonException;
import com.fasterxml.jackson.core.StreamReadFeature;
import com.fasterxml.jackson.core.json.JsonReadFeature;
import com.fasterxml.jackson.databind.JsonNode;
import com.fasterxml.jackson.databind.ObjectMapper;
import com.fasterxml.jackson.databind.json.JsonMapper;
import com.fasterxml.jackson.databind.node.ArrayNode;
import com.fasterxml.jackson.databind.node.JsonNodeFactory;
import com.fasterxml.jackson.databind.node.ObjectNode;
import com.fasterxml.jackson.databind.node.TextNode;
import com.fasterxml.jackson.dataformat.toml.TomlMapper;

import java.io.IOException;
import java.io.InputStream;
import java.io.UncheckedIOException;
import java.nio.file.Files;
import java.nio.file.NoSuchFileException;
import java.nio.file.Path;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import java.util.regex.Pattern;

/**
 * Reads scenarios (TOML or JSON), overlays them on the schema's defaults, applies
 * {@code --set KEY=VALUE} overrides and validates the result.
 *
 * <p>Structure (unknown keys, types, list lengths, finiteness) is checked against the bundled
 * {@code scenario.schema.json}; ranges and cross-field rules are enforced by the records. Every
 * failure is a {@link ScenarioException} whose message starts with the dotted key.
 */
public final class ScenarioLoader {
    private static final String SCHEMA_RESOURCE = "scenario.schema.json";
    private static final String BENCHMARK_RESOURCE = "benchmark.json";

    private static final ObjectMapper JSON = JsonMapper.builder()
            .enable(StreamReadFeature.STRICT_DUPLICATE_DETECTION)
            .build();
    /** Lenient number syntax for command-line values, so that e.g. {@code nan} is reported as not finite. */
    private static final ObjectMapper VALUE_PARSER = JsonMapper.builder()
            .enable(JsonReadFeature.ALLOW_NON_NUMERIC_NUMBERS)
            .enable(JsonReadFeature.ALLOW_LEADING_DECIMAL_POINT_FOR_NUMBERS)
            .enable(JsonReadFeature.ALLOW_TRAILING_DECIMAL_POINT_FOR_NUMBERS)
            .enable(JsonReadFeature.ALLOW_LEADING_PLUS_SIGN_FOR_NUMBERS)
            .build();
    private static final TomlMapper TOML = new TomlMapper();

    private static final JsonNode SCHEMA = readResource(SCHEMA_RESOURCE);
    private static final ObjectNode DEFAULTS = defaultsFromSchema(SCHEMA);

    private ScenarioLoader() {
    }

    /** The fully resolved default scenario, read from the schema's defaults (a fresh copy). */
    public static ObjectNode defaults() {
        return DEFAULTS.deepCopy();
    }

    /** The schema bundled with the program. */
    public static JsonNode schema() {
        return SCHEMA.deepCopy();
    }

    /** The embedded benchmark scenario (spec/scenarios/json/benchmark.json). */
    public static Scenario benchmark() {
        return benchmark(List.of());
    }

    /** The embedded benchmark with overrides. */
    public static Scenario benchmark(List<String> overrides) {
        return fromTree(withOverrides(benchmarkTree(), overrides));
    }

    /** The embedded benchmark as a partial scenario tree. */
    public static ObjectNode benchmarkTree() {
        return (ObjectNode) readResource(BENCHMARK_RESOURCE).deepCopy();
    }

    /** Loads a scenario file (.toml as TOML, anything else as JSON). */
    public static Scenario load(Path path) {
        return load(path, List.of());
    }

    /** Loads a scenario file and applies {@code KEY=VALUE} overrides before validation. */
    public static Scenario load(Path path, List<String> overrides) {
        return fromTree(withOverrides(readTree(path), overrides));
    }

    /** Parses a scenario file into a tree without validating it. */
    public static ObjectNode readTree(Path path) {
        String source = path.toString();
        boolean toml = source.toLowerCase(Locale.ROOT).endsWith(".toml");
        byte[] bytes;
        try {
            bytes = Files.readAllBytes(path);
        } catch (NoSuchFileException e) {
            throw new ScenarioException(source, "no such scenario file");
        } catch (IOException e) {
            throw new ScenarioException(source, "cannot be read", e.getMessage());
        }
        JsonNode tree;
        try {
            tree = toml ? TOML.readTree(bytes) : JSON.readTree(bytes);
        } catch (IOException e) {
            String msg = e instanceof JacksonException je ? je.getOriginalMessage() : e.getMessage();
            throw new ScenarioException(source, toml ? "is not valid TOML" : "is not valid JSON", msg);
        }
        if (tree == null || !tree.isObject()) {
            throw new ScenarioException(source, "must hold a table of scenario keys");
        }
        return (ObjectNode) tree;
    }

    /** Applies {@code KEY=VALUE} overrides (dotted keys) to a partial scenario tree, in order. */
    public static ObjectNode withOverrides(ObjectNode partial, List<String> overrides) {
        for (String assignment : overrides) {
            applyOverride(partial, assignment);
        }
        return partial;
    }

    /**
     * Sets one dotted key in a partial scenario tree. The value is parsed as a JSON number or list
     * (e.g. {@code 10}, {@code [0.1,2]}); anything that does not parse is taken as a string.
     */
    public static void applyOverride(ObjectNode partial, String assignment) {
        int eq = assignment.indexOf('=');
        if (eq <= 0) {
            throw new ScenarioException("--set", "expects KEY=VALUE", "got \"" + assignment + "\"");
        }
        String key = assignment.substring(0, eq).trim();
        String text = assignment.substring(eq + 1).trim();
        String[] parts = key.split("\\.", -1);
        for (String part : parts) {
            if (part.isEmpty()) {
                throw new ScenarioException("--set", "expects a dotted KEY such as plant.stiffness",
                        "got \"" + key + "\"");
            }
        }
        ObjectNode node = partial;
        StringBuilder prefix = new StringBuilder();
        for (int i = 0; i < parts.length - 1; i++) {
            if (prefix.length() > 0) {
                prefix.append('.');
            }
            prefix.append(parts[i]);
            JsonNode child = node.get(parts[i]);
            if (child == null) {
                node = node.putObject(parts[i]);
            } else if (child.isObject()) {
                node = (ObjectNode) child;
            } else {
                throw new ScenarioException(prefix.toString(), "is not a table", "cannot set " + key);
            }
        }
        node.set(parts[parts.length - 1], parseValue(text));
    }

    private static JsonNode parseValue(String text) {
        try {
            JsonNode v = VALUE_PARSER.readTree(text);
            if (v != null && !v.isMissingNode()) {
                return v;
            }
        } catch (JacksonException e) {
            // not a number or list: a string
        }
        return TextNode.valueOf(text);
    }

    /** Overlays a partial scenario tree on the defaults and validates it. */
    public static Scenario fromTree(JsonNode partial) {
        return build(resolve(partial));
    }

    /**
     * The defaults overlaid with a partial scenario: a section given as a table replaces the
     * defaults key by key; any other value replaces the default whole. Not validated.
     */
    public static ObjectNode resolve(JsonNode partial) {
        if (partial == null || !partial.isObject()) {
            throw new ScenarioException("scenario", "must be a table of scenario keys");
        }
        ObjectNode out = defaults();
        for (Map.Entry<String, JsonNode> e : partial.properties()) {
            JsonNode base = out.get(e.getKey());
            if (base != null && base.isObject() && e.getValue().isObject()) {
                ((ObjectNode) base).setAll((ObjectNode) e.getValue().deepCopy());
            } else {
                out.set(e.getKey(), e.getValue().deepCopy());
            }
        }
        return out;
    }

    private static Scenario build(ObjectNode tree) {
        checkStructure(tree);
        PlantParameters plant = new PlantParameters(
                num(tree, "plant", "link_inertia"),
                num(tree, "plant", "link_damping"),
                num(tree, "plant", "motor_inertia"),
                num(tree, "plant", "motor_damping"),
                num(tree, "plant", "stiffness"));
        Gains gains = new Gains(
                num(tree, "controller", "lambda"),
                num(tree, "controller", "k_s"),
                num(tree, "controller", "k_pm"),
                num(tree, "controller", "k_dm"));
        double[] jBounds = nums(tree, "adaptation", "J_bounds");
        double[] bBounds = nums(tree, "adaptation", "b_bounds");
        Adaptation adaptation = new Adaptation(
                num(tree, "adaptation", "gamma_J"),
                num(tree, "adaptation", "gamma_b"),
                jBounds[0], jBounds[1], bBounds[0], bBounds[1]);
        double[] state = nums(tree, "initial", "state");
        InitialState initial = new InitialState(state[0], state[1], state[2], state[3],
                num(tree, "initial", "J_hat"), num(tree, "initial", "b_hat"));
        Reference reference = new Reference(
                nums(tree, "reference", "amplitudes"),
                nums(tree, "reference", "frequencies"),
                nums(tree, "reference", "phases"),
                num(tree, "reference", "offset"));
        SimSettings sim = new SimSettings(
                num(tree, "sim", "dt"),
                num(tree, "sim", "t_final"),
                num(tree, "limits", "max_deflection"));
        return new Scenario(tree.get("name").textValue(), tree.get("description").textValue(),
                plant, gains, adaptation, initial, reference, sim);
    }

    private static double num(ObjectNode tree, String section, String key) {
        return tree.get(section).get(key).doubleValue();
    }

    private static double[] nums(ObjectNode tree, String section, String key) {
        JsonNode array = tree.get(section).get(key);
        double[] out = new double[array.size()];
        for (int i = 0; i < out.length; i++) {
            out[i] = array.get(i).doubleValue();
        }
        return out;
    }

    // ---------------------------------------------------------------- structure, from the schema

    private static void checkStructure(ObjectNode tree) {
        JsonNode properties = SCHEMA.get("properties");
        for (Map.Entry<String, JsonNode> e : tree.properties()) {
            if (!properties.has(e.getKey())) {
                throw new ScenarioException(e.getKey(), "unknown key");
            }
        }
        for (Map.Entry<String, JsonNode> e : tree.properties()) {
            checkValue(e.getKey(), properties.get(e.getKey()), e.getValue());
        }
    }

    private static void checkValue(String key, JsonNode prop, JsonNode value) {
        String type = prop.path("type").asText();
        switch (type) {
            case "object" -> checkObject(key, prop, value);
            case "number" -> checkNumber(key, value);
            case "string" -> checkString(key, prop, value);
            case "array" -> checkArray(key, prop, value);
            default -> throw new IllegalStateException("schema type not handled: " + type + " at " + key);
        }
    }

    private static void checkObject(String key, JsonNode prop, JsonNode value) {
        if (!value.isObject()) {
            throw new ScenarioException(key, "must be a table", "got " + describe(value));
        }
        JsonNode properties = prop.get("properties");
        for (Map.Entry<String, JsonNode> e : value.properties()) {
            if (!properties.has(e.getKey())) {
                throw new ScenarioException(key + "." + e.getKey(), "unknown key");
            }
        }
        for (Map.Entry<String, JsonNode> e : value.properties()) {
            checkValue(key + "." + e.getKey(), properties.get(e.getKey()), e.getValue());
        }
    }

    private static void checkNumber(String key, JsonNode value) {
        if (!value.isNumber()) {
            throw new ScenarioException(key, "must be a number", "got " + describe(value));
        }
        if (!Double.isFinite(value.doubleValue())) {
            throw new ScenarioException(key, "must be finite", "got " + value.doubleValue());
        }
    }

    private static void checkString(String key, JsonNode prop, JsonNode value) {
        if (!value.isTextual()) {
            throw new ScenarioException(key, "must be a string", "got " + describe(value));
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
                throw new ScenarioException(key, "must be a list of numbers",
                        "entry " + i + " is " + describe(item));
            }
            if (!Double.isFinite(item.doubleValue())) {
                throw new ScenarioException(key, "entries must be finite",
                        "entry " + i + " is " + item.doubleValue());
            }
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

    private static String describe(JsonNode value) {
        if (value.isObject()) {
            return "a table";
        }
        String text = value.toString();
        return text.length() > 60 ? text.substring(0, 57) + "..." : text;
    }

    // ---------------------------------------------------------------- resolved form

    /** The fully resolved form of a scenario, as in spec/scenarios/json (phases filled in). */
    public static ObjectNode toTree(Scenario sc) {
        JsonNodeFactory f = JsonNodeFactory.instance;
        ObjectNode root = f.objectNode();
        root.put("name", sc.name());
        root.put("description", sc.description());
        ObjectNode plant = root.putObject("plant");
        plant.put("link_inertia", sc.plant().linkInertia());
        plant.put("link_damping", sc.plant().linkDamping());
        plant.put("motor_inertia", sc.plant().motorInertia());
        plant.put("motor_damping", sc.plant().motorDamping());
        plant.put("stiffness", sc.plant().stiffness());
        ObjectNode controller = root.putObject("controller");
        controller.put("lambda", sc.gains().lambda());
        controller.put("k_s", sc.gains().kS());
        controller.put("k_pm", sc.gains().kPm());
        controller.put("k_dm", sc.gains().kDm());
        ObjectNode adaptation = root.putObject("adaptation");
        adaptation.put("gamma_J", sc.adaptation().gammaJ());
        adaptation.put("gamma_b", sc.adaptation().gammaB());
        adaptation.set("J_bounds", array(sc.adaptation().jMin(), sc.adaptation().jMax()));
        adaptation.set("b_bounds", array(sc.adaptation().bMin(), sc.adaptation().bMax()));
        ObjectNode initial = root.putObject("initial");
        initial.put("J_hat", sc.initial().jHat());
        initial.put("b_hat", sc.initial().bHat());
        InitialState s = sc.initial();
        initial.set("state", array(s.q(), s.qDot(), s.theta(), s.thetaDot()));
        ObjectNode reference = root.putObject("reference");
        reference.set("amplitudes", array(sc.reference().amplitudes()));
        reference.set("frequencies", array(sc.reference().frequencies()));
        reference.set("phases", array(sc.reference().phases()));
        reference.put("offset", sc.reference().offset());
        ObjectNode sim = root.putObject("sim");
        sim.put("dt", sc.sim().dt());
        sim.put("t_final", sc.sim().tFinal());
        ObjectNode limits = root.putObject("limits");
        limits.put("max_deflection", sc.sim().maxDeflection());
        return root;
    }

    private static ArrayNode array(double... values) {
        ArrayNode a = JsonNodeFactory.instance.arrayNode(values.length);
        for (double v : values) {
            a.add(v);
        }
        return a;
    }

    // ---------------------------------------------------------------- resources

    private static JsonNode readResource(String name) {
        try (InputStream in = ScenarioLoader.class.getResourceAsStream(name)) {
            if (in == null) {
                throw new IllegalStateException("resource missing from the build: org/flexarm/" + name);
            }
            return JSON.readTree(in);
        } catch (IOException e) {
            throw new UncheckedIOException("cannot read resource " + name, e);
        }
    }

    private static ObjectNode defaultsFromSchema(JsonNode schema) {
        ObjectNode out = JsonNodeFactory.instance.objectNode();
        for (Map.Entry<String, JsonNode> e : schema.get("properties").properties()) {
            JsonNode prop = e.getValue();
            if ("object".equals(prop.path("type").asText())) {
                ObjectNode section = out.putObject(e.getKey());
                for (Map.Entry<String, JsonNode> p : prop.get("properties").properties()) {
                    section.set(p.getKey(), p.getValue().get("default").deepCopy());
                }
            } else {
                out.set(e.getKey(), prop.get("default").deepCopy());
            }
        }
        return out;
    }
}
