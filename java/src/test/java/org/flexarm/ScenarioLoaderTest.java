package org.flexarm;

import com.fasterxml.jackson.databind.JsonNode;
import com.fasterxml.jackson.databind.node.ObjectNode;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.MethodSource;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.Map;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertDoesNotThrow;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

class ScenarioLoaderTest {

    static List<Path> tomlScenarios() {
        return Spec.files(Spec.path("scenarios"), ".toml");
    }

    @ParameterizedTest(name = "{0}")
    @MethodSource("tomlScenarios")
    void tomlAndResolvedJsonAgree(Path toml) {
        String stem = toml.getFileName().toString().replace(".toml", "");
        Path json = Spec.path("scenarios", "json", stem + ".json");
        Scenario fromToml = ScenarioLoader.load(toml);
        Scenario fromJson = ScenarioLoader.load(json);
        assertEquals(fromJson, fromToml);
        // The resolved form is exactly the spec's fully resolved JSON.
        assertEquals(Spec.json(json), ScenarioLoader.toTree(fromToml));
        // And it reads back to the same scenario.
        assertEquals(fromToml, ScenarioLoader.fromTree(ScenarioLoader.toTree(fromToml)));
    }

    @Test
    void defaultsComeFromTheSchema() {
        ObjectNode defaults = ScenarioLoader.defaults();
        JsonNode schema = Spec.json(Spec.path("schema", "scenario.schema.json"));
        for (Map.Entry<String, JsonNode> section : schema.get("properties").properties()) {
            JsonNode prop = section.getValue();
            if (prop.has("properties")) {
                for (Map.Entry<String, JsonNode> key : prop.get("properties").properties()) {
                    assertEquals(key.getValue().get("default"), defaults.get(section.getKey()).get(key.getKey()),
                            section.getKey() + "." + key.getKey());
                }
            } else {
                assertEquals(prop.get("default"), defaults.get(section.getKey()), section.getKey());
            }
        }
        // The defaults are the lesson's benchmark, apart from the name's description.
        Scenario empty = ScenarioLoader.fromTree(Spec.JSON.createObjectNode());
        Scenario benchmark = ScenarioLoader.benchmark();
        assertEquals("benchmark", empty.name());
        assertEquals("", empty.description());
        assertEquals(benchmark.plant(), empty.plant());
        assertEquals(benchmark.gains(), empty.gains());
        assertEquals(benchmark.adaptation(), empty.adaptation());
        assertEquals(benchmark.initial(), empty.initial());
        assertEquals(benchmark.reference(), empty.reference());
        assertEquals(benchmark.sim(), empty.sim());
        assertEquals(24000, empty.sim().steps());
    }

    /** Whether the schema marks a key (or its section) as a core-profile option. */
    static boolean isCore(JsonNode section, JsonNode key) {
        return "core".equals(section.path("x-profile").asText()) || "core".equals(key.path("x-profile").asText());
    }

    /** The type names of a schema entry: "number", or ["number", "string"] as a list. */
    static List<String> types(JsonNode p) {
        JsonNode t = p.get("type");
        List<String> out = new ArrayList<>();
        if (t.isArray()) {
            t.forEach(x -> out.add(x.asText()));
        } else {
            out.add(t.asText());
        }
        return out;
    }

    /**
     * Each numeric bound the schema states for a one-joint-profile key is enforced, with the
     * dotted key in the message; every type the schema uses is checked.
     */
    @Test
    void schemaRangesAreEnforced() {
        JsonNode schema = Spec.json(Spec.path("schema", "scenario.schema.json"));
        int checked = 0;
        for (Map.Entry<String, JsonNode> section : schema.get("properties").properties()) {
            JsonNode props = section.getValue().get("properties");
            if (props == null) {
                continue;
            }
            for (Map.Entry<String, JsonNode> key : props.properties()) {
                String dotted = section.getKey() + "." + key.getKey();
                JsonNode p = key.getValue();
                boolean core = isCore(section.getValue(), p);
                List<String> types = types(p);
                if (p.has("exclusiveMinimum")) {
                    double bound = p.get("exclusiveMinimum").asDouble();
                    assertRejected(dotted, bound);
                    assertRejected(dotted, bound - 1.0);
                    checked += core ? 0 : 1;
                }
                if (p.has("minimum")) {
                    double bound = p.get("minimum").asDouble();
                    assertRejected(dotted, bound - 1e-3);
                    boolean atDefault = p.get("default").isNumber() && p.get("default").asDouble() == bound;
                    if (!core || atDefault) {
                        assertDoesNotThrow(() -> set(dotted + "=" + bound), dotted);
                    } else {
                        assertRejected(dotted, Double.toString(bound), ScenarioSchema.PROFILE_RULE);
                    }
                    checked += core ? 0 : 1;
                }
                if (types.contains("number") || types.contains("integer")) {
                    String what = types.size() > 1 ? "must be a number or \"plant\""
                            : types.contains("integer") ? "must be an integer" : "must be a number";
                    assertRejected(dotted, "\"x\"", what);
                    assertRejected(dotted, "true", what);
                    assertRejected(dotted, "[1]", what);
                    assertRejected(dotted, "nan", what); // --set reads no TOML nan or inf: the bare text
                    assertRejected(dotted, "-inf", what);
                    assertRejected(dotted, "1e400", "must be a finite number");
                    assertRejected(dotted, "9007199254740993", "must be an integer of magnitude at most 2^53");
                    assertRejected(dotted, "-9007199254740993", "must be an integer of magnitude at most 2^53");
                }
                if (types.contains("integer") && types.size() == 1) {
                    assertRejected(dotted, "1.5", "must be a whole number");
                }
                if (types.equals(List.of("string")) && p.has("enum")) {
                    assertRejected(dotted, "no_such_kind", "must be one of");
                    assertRejected(dotted, "3", "must be a string");
                }
                if (types.equals(List.of("array"))) {
                    assertRejected(dotted, "[1e400, 1]", "must be a finite number");
                    assertRejected(dotted, "[[1], [2]]", ScenarioLoader.SET_RULE); // in a file: InputRulesTest.nestingDepth
                }
            }
        }
        assertEquals(14, checked, "bounds of the one-joint profile");
    }

    /** A TOML literal of a schema default: 0.0, 3, "text". */
    private static String literal(JsonNode v) {
        return v.isTextual() ? "\"" + v.asText() + "\"" : v.toString();
    }

    /** A value of the key's type and range that is not its default, or null when it has none. */
    private static String otherValue(JsonNode p) {
        List<String> types = types(p);
        JsonNode d = p.get("default");
        if (types.contains("number") && !d.isNumber()) {
            return "1.5";
        }
        if (types.equals(List.of("integer"))) {
            return Long.toString(d.asLong() + 1);
        }
        if (types.equals(List.of("number"))) {
            return Double.toString(d.asDouble() + 1.0);
        }
        if (types.equals(List.of("string")) && p.has("enum")) {
            for (JsonNode e : p.get("enum")) {
                if (!e.asText().equals(d.asText())) {
                    return e.asText();
                }
            }
        }
        return null;
    }

    /**
     * Every core-profile key of the schema (found by its mark, not by a list) is accepted at its
     * default, by --set and in files of both formats, and refused with the profile message at any
     * other valid value.
     */
    @Test
    void coreKeysHoldOnlyTheirDefault(@TempDir Path tmp) throws IOException {
        JsonNode schema = Spec.json(Spec.path("schema", "scenario.schema.json"));
        ObjectNode allDefaults = Spec.JSON.createObjectNode();
        StringBuilder toml = new StringBuilder();
        int core = 0;
        int refused = 0;
        for (Map.Entry<String, JsonNode> section : schema.get("properties").properties()) {
            JsonNode props = section.getValue().get("properties");
            if (props == null) {
                continue;
            }
            toml.append('[').append(section.getKey()).append("]\n");
            for (Map.Entry<String, JsonNode> key : props.properties()) {
                if (!isCore(section.getValue(), key.getValue())) {
                    continue;
                }
                core++;
                String dotted = section.getKey() + "." + key.getKey();
                JsonNode d = key.getValue().get("default");
                assertEquals(ScenarioLoader.benchmark(), set(dotted + "=" + literal(d)), dotted);
                allDefaults.with(section.getKey()).set(key.getKey(), d);
                toml.append(key.getKey()).append(" = ").append(literal(d)).append('\n');
                String other = otherValue(key.getValue());
                if (other != null) {
                    ScenarioException e = assertThrows(ScenarioException.class, () -> set(dotted + "=" + other),
                            dotted + "=" + other);
                    assertEquals(dotted + ": " + ScenarioSchema.PROFILE_RULE, e.getMessage());
                    assertEquals(dotted, e.key());
                    refused++;
                }
            }
        }
        assertTrue(core >= 30, "core keys found in the schema: " + core);
        assertTrue(refused >= 30, "core keys with a non-default value tried: " + refused);
        assertEquals(ScenarioSchema.PROFILE_RULE,
                "supported by the C++ and Python implementations only (this one runs the one-joint profile)");

        Path json = tmp.resolve("core.json");
        Files.writeString(json, allDefaults.toString());
        assertEquals(ScenarioLoader.benchmark().plant(), ScenarioLoader.load(json).plant());
        Path tomlFile = tmp.resolve("core.toml");
        Files.writeString(tomlFile, toml.toString());
        assertEquals(ScenarioLoader.benchmark().gains(), ScenarioLoader.load(tomlFile).gains());
        // "plant" as a bare --set value is the string default of the controller's nominal model.
        assertDoesNotThrow(() -> set("controller.stiffness=plant", "controller.motor_inertia = plant"));
        assertRejected("controller.stiffness", "40", ScenarioSchema.PROFILE_RULE);
        assertRejected("controller.stiffness", "0", "must be > 0");
        assertRejected("controller.stiffness", "plants", "must be a number or \"plant\"");
        // A whole core section at its defaults, or empty, is the benchmark; a changed key is refused.
        Files.writeString(json, "{\"actuator\": {}, \"sensing\": {\"seed\": 1, \"velocity\": \"exact\"}}");
        assertDoesNotThrow(() -> ScenarioLoader.load(json));
        Files.writeString(json, "{\"sensing\": {\"velocity\": \"filtered_difference\"}}");
        ScenarioException e = assertThrows(ScenarioException.class, () -> ScenarioLoader.load(json));
        assertEquals("sensing.velocity: " + ScenarioSchema.PROFILE_RULE, e.getMessage());
        Files.writeString(json, "{\"actuator\": {\"max_torque\": 2}}");
        assertEquals("actuator.max_torque", assertThrows(ScenarioException.class, () -> ScenarioLoader.load(json)).key());
        Files.writeString(json, "{\"actuator\": {\"max_torqe\": 0}}");
        assertEquals("unknown key (did you mean actuator.max_torque?)",
                assertThrows(ScenarioException.class, () -> ScenarioLoader.load(json)).rule());
        // Integer keys: 2.0 is a whole number (at the default it is accepted), 2.5 is not.
        assertDoesNotThrow(() -> set("sensing.seed=1.0"));
        assertRejected("sensing.seed", "2.5", "must be a whole number");
    }

    /** A key or section the schema marks core later is handled with no change to the Java code. */
    @Test
    void aNewCoreKeyNeedsNoJavaChange() {
        ObjectNode schema = (ObjectNode) Spec.json(Spec.path("schema", "scenario.schema.json"));
        ObjectNode plantProps = (ObjectNode) schema.get("properties").get("plant").get("properties");
        ObjectNode backlash = plantProps.putObject("backlash");
        backlash.put("type", "number").put("default", 0.0).put("minimum", 0).put("x-profile", "core");
        ObjectNode thermal = ((ObjectNode) schema.get("properties")).putObject("thermal");
        thermal.put("type", "object").put("x-profile", "core");
        thermal.putObject("properties").putObject("ambient").put("type", "number").put("default", 20.0);
        ScenarioSchema s = new ScenarioSchema(schema);

        ObjectNode tree = s.defaults();
        assertEquals(0.0, tree.get("plant").get("backlash").asDouble());
        assertEquals(20.0, tree.get("thermal").get("ambient").asDouble());
        assertDoesNotThrow(() -> s.check(tree));
        assertTrue(s.coreKeys().contains("plant.backlash"));
        assertTrue(s.coreKeys().contains("thermal.ambient"));
        assertFalse(s.coreKeys().contains("plant.stiffness"));

        ((ObjectNode) tree.get("plant")).put("backlash", 0.01);
        ScenarioException e = assertThrows(ScenarioException.class, () -> s.check(tree));
        assertEquals("plant.backlash: " + ScenarioSchema.PROFILE_RULE, e.getMessage());
        ((ObjectNode) tree.get("plant")).put("backlash", -1);
        assertEquals("plant.backlash: must be >= 0 (got -1)",
                assertThrows(ScenarioException.class, () -> s.check(tree)).getMessage());
        ((ObjectNode) tree.get("plant")).put("backlash", 0);
        ((ObjectNode) tree.get("thermal")).put("ambient", 25);
        assertEquals("thermal.ambient", assertThrows(ScenarioException.class, () -> s.check(tree)).key());
    }

    private static Scenario set(String... assignments) {
        return ScenarioLoader.benchmark(List.of(assignments));
    }

    private static void assertRejected(String key, double value) {
        assertRejected(key, Double.toString(value), key);
    }

    private static void assertRejected(String key, String value, String expected) {
        ScenarioException e = assertThrows(ScenarioException.class, () -> set(key + "=" + value), key + "=" + value);
        assertTrue(e.getMessage().startsWith(key + ": "), e.getMessage());
        assertTrue(e.getMessage().contains(expected), e.getMessage());
    }

    @Test
    void messageNamesKeyRuleAndValue() {
        ScenarioException e = assertThrows(ScenarioException.class, () -> set("plant.stiffness=-40"));
        assertEquals("plant.stiffness: must be > 0 (got -40)", e.getMessage());
        assertEquals("plant.stiffness", e.key());
        assertEquals("must be > 0", e.rule());
    }

    @Test
    void overridesNumbersAndLists() {
        Scenario sc = set("plant.stiffness=10", "reference.amplitudes=[0.1, 2]", "reference.frequencies=[1,2]",
                "reference.phases=[]", "sim.t_final=0.1", "name=custom");
        assertEquals(10.0, sc.plant().stiffness());
        assertArrayEquals(new double[] {0.1, 2.0}, sc.reference().amplitudes());
        assertArrayEquals(new double[] {0.0, 0.0}, sc.reference().phases());
        assertEquals(200, sc.sim().steps());
        assertEquals("custom", sc.name());
    }

    @Test
    void integersAreNumbersBooleansAndStringsAreNot() {
        assertEquals(40.0, set("plant.stiffness=40").plant().stiffness());
        assertEquals(12.0, ScenarioLoader.fromTree(parse("{\"sim\": {\"t_final\": 12}}")).sim().tFinal());
        assertRejected("plant.stiffness", "true", "must be a number");
        assertRejected("plant.stiffness", "\"40\"", "must be a number");
        assertRejected("adaptation.J_bounds", "[0.05, true]", "must be a list of numbers");
        assertRejected("adaptation.J_bounds", "0.05", "must be a list of numbers");
        assertRejected("name", "3", "must be a string");
        assertRejected("name", "a b", "must match");
        assertRejected("description", "[1]", "must be a string");
        assertRejected("plant", "3", "set one key, such as plant.link_inertia");
    }

    @Test
    void badOverrides() {
        assertThrows(ScenarioException.class, () -> set("plant.stiffness"));
        assertThrows(ScenarioException.class, () -> set("=3"));
        assertThrows(ScenarioException.class, () -> set("plant..stiffness=3"));
        ScenarioException e = assertThrows(ScenarioException.class, () -> set("name.first=3"));
        assertEquals("name", e.key());
        e = assertThrows(ScenarioException.class, () -> set("plant.stifness=3"));
        assertEquals("plant.stifness", e.key());
        assertEquals("unknown key (did you mean plant.stiffness?)", e.rule());
        e = assertThrows(ScenarioException.class, () -> set("solver.dt=3"));
        assertEquals("solver.dt", e.key()); // the key as given, as the Python tool names it
    }

    @Test
    void crossFieldRules() {
        assertEquals("sim.dt", assertThrows(ScenarioException.class, () -> set("sim.dt=0.012")).key());
        assertDoesNotThrow(() -> set("sim.dt=0.01", "sim.t_final=12"));
        assertEquals("sim.t_final", assertThrows(ScenarioException.class,
                () -> set("sim.dt=1e-6", "sim.t_final=60")).key());
        assertDoesNotThrow(() -> set("sim.t_final=12.000000001"));
        assertEquals("initial.J_hat", assertThrows(ScenarioException.class, () -> set("initial.J_hat=0.01")).key());
        assertDoesNotThrow(() -> set("initial.J_hat=2.0"));
        assertDoesNotThrow(() -> set("initial.state=[0,0,0.1,0]", "limits.max_deflection=0.1"));
        assertEquals("adaptation.b_bounds", assertThrows(ScenarioException.class,
                () -> set("adaptation.b_bounds=[-1, 2]", "initial.b_hat=0")).key());
        assertEquals("reference.phases", assertThrows(ScenarioException.class,
                () -> set("reference.phases=[0]")).key());
    }

    @Test
    void filesOfBothFormats(@TempDir Path tmp) throws IOException {
        Path toml = tmp.resolve("s.toml");
        Files.writeString(toml, "name = \"t1\"\n[plant]\nstiffness = 20   # integer-valued float\n"
                + "[sim]\nt_final = 1\n");
        Scenario sc = ScenarioLoader.load(toml);
        assertEquals("t1", sc.name());
        assertEquals(20.0, sc.plant().stiffness());
        assertEquals(2000, sc.sim().steps());

        Files.writeString(toml, "[plant]\nstiffness = nan\n");
        assertEquals("plant.stiffness", assertThrows(ScenarioException.class, () -> ScenarioLoader.load(toml)).key());
        Files.writeString(toml, "[plant]\nstiffness = inf\n");
        assertEquals("plant.stiffness", assertThrows(ScenarioException.class, () -> ScenarioLoader.load(toml)).key());
        Files.writeString(toml, "[plant\n");
        assertThrows(ScenarioException.class, () -> ScenarioLoader.load(toml));

        Path json = tmp.resolve("s.json");
        Files.writeString(json, "{\"plant\": {\"stiffness\": 20, \"stiffness\": 30}}");
        assertThrows(ScenarioException.class, () -> ScenarioLoader.load(json));
        Files.writeString(json, "[1, 2]");
        assertThrows(ScenarioException.class, () -> ScenarioLoader.load(json));
        assertThrows(ScenarioException.class, () -> ScenarioLoader.load(tmp.resolve("missing.json")));
    }

    @Test
    void recordsAreImmutable() {
        Scenario sc = ScenarioLoader.benchmark();
        double[] a = sc.reference().amplitudes();
        a[0] = 99;
        assertEquals(0.5, sc.reference().amplitudes()[0]);
        double[] source = {0.5};
        Reference r = new Reference(source, new double[] {1.0}, new double[0], 0.0);
        source[0] = 7;
        assertEquals(0.5, r.amplitudes()[0]);
    }

    private static JsonNode parse(String json) {
        try {
            return Spec.JSON.readTree(json);
        } catch (IOException e) {
            throw new AssertionError(e);
        }
    }
}
