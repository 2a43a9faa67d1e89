package org.flexarm;

import com.fasterxml.jackson.core.JacksonException;
import com.fasterxml.jackson.core.JsonFactory;
import com.fasterxml.jackson.core.JsonParser;
import com.fasterxml.jackson.core.StreamReadConstraints;
import com.fasterxml.jackson.core.StreamReadFeature;
import com.fasterxml.jackson.core.exc.StreamConstraintsException;
import com.fasterxml.jackson.databind.DeserializationFeature;
import com.fasterxml.jackson.databind.JsonNode;
import com.fasterxml.jackson.databind.ObjectMapper;
import com.fasterxml.jackson.databind.json.JsonMapper;
import com.fasterxml.jackson.databind.node.ArrayNode;
import com.fasterxml.jackson.databind.node.JsonNodeFactory;
import com.fasterxml.jackson.databind.node.ObjectNode;
import com.fasterxml.jackson.databind.node.TextNode;
import com.fasterxml.jackson.dataformat.toml.TomlFactory;
import com.fasterxml.jackson.dataformat.toml.TomlMapper;
import com.fasterxml.jackson.dataformat.toml.TomlReadFeature;
import com.fasterxml.jackson.databind.node.POJONode;

import java.io.IOException;
import java.io.InputStream;
import java.io.UncheckedIOException;
import java.net.JarURLConnection;
import java.net.URISyntaxException;
import java.net.URL;
import java.nio.charset.CharacterCodingException;
import java.nio.charset.CodingErrorAction;
import java.nio.charset.StandardCharsets;
import java.nio.ByteBuffer;
import java.nio.file.Files;
import java.nio.file.NoSuchFileException;
import java.nio.file.Path;
import java.nio.file.attribute.BasicFileAttributes;
import java.util.ArrayList;
import java.util.Enumeration;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import java.util.jar.JarEntry;
import java.util.jar.JarFile;
import java.util.regex.Matcher;
import java.util.regex.Pattern;
import java.util.stream.Stream;

/**
 * Reads scenarios (TOML or JSON files, or the built-in scenarios bundled from spec/scenarios),
 * overlays them on the schema's defaults, applies {@code --set KEY=VALUE} overrides and validates
 * the result.
 *
 * <p>Input follows spec/CLI.md, "Reading input": the extension (in any letter case) decides the
 * format; the file must be a regular file of at most 1 MiB; trailing content, nesting deeper than
 * 64 levels and duplicate keys are errors. Structure (unknown keys, types, list lengths, finite
 * numbers, integer magnitudes, the profile of core keys) is checked against the bundled
 * {@code scenario.schema.json} by {@link ScenarioSchema}; ranges and cross-field rules of the
 * one-joint profile are enforced by the records. Every failure is a {@link ScenarioException}
 * whose message starts with the dotted key or the file.
 */
public final class ScenarioLoader {
    private static final String SCHEMA_RESOURCE = "scenario.schema.json";
    private static final String SCENARIO_FOLDER = "scenarios/";

    /** The largest scenario file read, in bytes (1 MiB). */
    public static final int MAX_FILE_BYTES = 1 << 20;
    /** The deepest nesting of arrays and tables a document may have. */
    public static final int MAX_DEPTH = 64;

    private static final StreamReadConstraints CONSTRAINTS = StreamReadConstraints.builder()
            .maxNestingDepth(MAX_DEPTH)
            .build();

    private static final ObjectMapper JSON = JsonMapper.builder(
                    JsonFactory.builder().streamReadConstraints(CONSTRAINTS).build())
            .enable(StreamReadFeature.STRICT_DUPLICATE_DETECTION)
            .enable(DeserializationFeature.FAIL_ON_TRAILING_TOKENS)
            .build();
    /** TOML dates and times are read as such (a value of no scenario key's type), not as text. */
    private static final TomlMapper TOML = new TomlMapper(
            TomlFactory.builder().streamReadConstraints(CONSTRAINTS).enable(TomlReadFeature.PARSE_JAVA_TIME).build());

    private static final ScenarioSchema SCHEMA = new ScenarioSchema(readResource(SCHEMA_RESOURCE));

    private ScenarioLoader() {
    }

    /** The fully resolved default scenario, read from the schema's defaults (a fresh copy). */
    public static ObjectNode defaults() {
        return SCHEMA.defaults();
    }

    /** The structure of a scenario, from the bundled schema. */
    static ScenarioSchema structure() {
        return SCHEMA;
    }

    // ---------------------------------------------------------------- built-in scenarios

    /** The names of the built-in scenarios (the files of spec/scenarios, bundled), sorted. */
    public static List<String> builtinNames() {
        URL probe = ScenarioLoader.class.getResource(SCENARIO_FOLDER + "benchmark.toml");
        if (probe == null) {
            throw new IllegalStateException("resource missing from the build: org/flexarm/scenarios/benchmark.toml");
        }
        List<String> names = new ArrayList<>();
        try {
            if ("jar".equals(probe.getProtocol())) {
                JarURLConnection c = (JarURLConnection) probe.openConnection();
                c.setUseCaches(false);
                String folder = c.getEntryName().substring(0, c.getEntryName().lastIndexOf('/') + 1);
                try (JarFile jar = c.getJarFile()) {
                    for (Enumeration<JarEntry> e = jar.entries(); e.hasMoreElements(); ) {
                        String entry = e.nextElement().getName();
                        if (entry.startsWith(folder) && entry.endsWith(".toml") && entry.indexOf('/', folder.length()) < 0) {
                            names.add(entry.substring(folder.length(), entry.length() - ".toml".length()));
                        }
                    }
                }
            } else {
                try (Stream<Path> s = Files.list(Path.of(probe.toURI()).getParent())) {
                    s.map(p -> p.getFileName().toString()).filter(n -> n.endsWith(".toml"))
                            .forEach(n -> names.add(n.substring(0, n.length() - ".toml".length())));
                }
            }
        } catch (IOException e) {
            throw new UncheckedIOException("cannot list the built-in scenarios", e);
        } catch (URISyntaxException e) {
            throw new IllegalStateException(e);
        }
        names.sort(null);
        return names;
    }

    /** Whether {@code name} is a built-in scenario. */
    public static boolean isBuiltin(String name) {
        return name.matches("[A-Za-z0-9_][A-Za-z0-9_.-]*")
                && ScenarioLoader.class.getResource(SCENARIO_FOLDER + name + ".toml") != null;
    }

    /** A built-in scenario as a partial tree, unvalidated. */
    public static ObjectNode builtinTree(String name) {
        if (!isBuiltin(name)) {
            throw new ScenarioException(name, "not a built-in scenario", "built-in: " + String.join(", ", builtinNames()));
        }
        try (InputStream in = ScenarioLoader.class.getResourceAsStream(SCENARIO_FOLDER + name + ".toml")) {
            return parse(in.readAllBytes(), true, "built-in scenario " + name);
        } catch (IOException e) {
            throw new UncheckedIOException("cannot read the built-in scenario " + name, e);
        }
    }

    /** A built-in scenario with overrides, validated. */
    public static Scenario builtin(String name, List<String> overrides) {
        return fromTree(withOverrides(builtinTree(name), overrides));
    }

    /** The built-in benchmark scenario (spec/scenarios/benchmark.toml). */
    public static Scenario benchmark() {
        return benchmark(List.of());
    }

    /** The built-in benchmark with overrides. */
    public static Scenario benchmark(List<String> overrides) {
        return builtin("benchmark", overrides);
    }

    // ---------------------------------------------------------------- files

    /** Loads a scenario file (.toml as TOML, .json as JSON, in any letter case). */
    public static Scenario load(Path path) {
        return load(path, List.of());
    }

    /** Loads a scenario file and applies {@code KEY=VALUE} overrides before validation. */
    public static Scenario load(Path path, List<String> overrides) {
        return fromTree(withOverrides(readTree(path), overrides));
    }

    /** Whether a file name says TOML (true), JSON (false); anything else is an error naming the file. */
    static boolean isToml(Path path, String source) {
        String name = path.getFileName() == null ? "" : path.getFileName().toString().toLowerCase(Locale.ROOT);
        if (name.endsWith(".toml")) {
            return true;
        }
        if (name.endsWith(".json")) {
            return false;
        }
        throw new ScenarioException(source, "must be a .toml or .json file");
    }

    /**
     * Reads a scenario file into a tree without validating it: a regular file of at most
     * {@link #MAX_FILE_BYTES} bytes (never more is read), TOML or JSON by its extension.
     */
    public static ObjectNode readTree(Path path) {
        return readTree(path, path.toString());
    }

    /** As {@link #readTree(Path)}, naming the file as {@code shown} in messages. */
    public static ObjectNode readTree(Path path, String shown) {
        String source = shown;
        BasicFileAttributes attrs;
        try {
            attrs = Files.readAttributes(path, BasicFileAttributes.class);
        } catch (NoSuchFileException e) {
            isToml(path, source);
            throw new ScenarioException(source, "no such scenario file");
        } catch (IOException e) {
            throw new ScenarioException(source, "cannot be read", e.getMessage());
        }
        if (attrs.isDirectory()) {
            throw new ScenarioException(source, "must be a regular file", "it is a directory");
        }
        if (!attrs.isRegularFile()) {
            throw new ScenarioException(source, "must be a regular file", "it is a device, FIFO or socket");
        }
        boolean toml = isToml(path, source);
        if (attrs.size() > MAX_FILE_BYTES) {
            throw new ScenarioException(source, "must be at most 1 MiB (1,048,576 bytes)", "it has " + attrs.size());
        }
        byte[] bytes;
        try (InputStream in = Files.newInputStream(path)) {
            bytes = in.readNBytes(MAX_FILE_BYTES + 1);
        } catch (IOException e) {
            throw new ScenarioException(source, "cannot be read", e.getMessage());
        }
        if (bytes.length > MAX_FILE_BYTES) {
            throw new ScenarioException(source, "must be at most 1 MiB (1,048,576 bytes)", "it grew while read");
        }
        return parse(bytes, toml, source);
    }

    /** Parses a document (TOML or JSON) into a tree; syntax, depth and duplicate keys are checked. */
    static ObjectNode parse(byte[] bytes, boolean toml, String source) {
        JsonNode tree;
        try {
            if (toml) {
                String text = utf8(bytes, source);
                try {
                    tree = TOML.readTree(text);
                } catch (java.time.DateTimeException e) {
                    throw new ScenarioException(source, "is not valid TOML", e.getMessage());
                } catch (JacksonException e) {
                    String msg = String.valueOf(e.getOriginalMessage());
                    if (msg.startsWith("Duplicate key") || msg.startsWith("Table redefined")) {
                        String key = TomlKeys.findDuplicate(text);
                        if (key != null) {
                            throw new ScenarioException(key, "duplicate key");
                        }
                        throw new ScenarioException(source, "duplicate key", where(e));
                    }
                    throw e;
                }
            } else {
                tree = JSON.readTree(bytes);
            }
        } catch (StreamConstraintsException e) {
            String msg = String.valueOf(e.getOriginalMessage());
            if (msg.contains("nesting depth")) {
                throw new ScenarioException(source, "must not nest deeper than " + MAX_DEPTH + " levels");
            }
            throw new ScenarioException(source, toml ? "is not valid TOML" : "is not valid JSON", msg);
        } catch (JacksonException e) {
            String msg = String.valueOf(e.getOriginalMessage());
            if (!toml && msg.startsWith("Duplicate field") && e.getProcessor() instanceof JsonParser p) {
                String pointer = p.getParsingContext().pathAsPointer().toString();
                throw new ScenarioException(pointer.substring(1).replace('/', '.'), "duplicate key");
            }
            throw new ScenarioException(source, toml ? "is not valid TOML" : "is not valid JSON",
                    msg + " " + where(e));
        } catch (IOException e) {
            throw new ScenarioException(source, "cannot be read", e.getMessage());
        }
        if (tree == null || !tree.isObject()) {
            throw new ScenarioException(source, "must hold a table of scenario keys");
        }
        return (ObjectNode) convertDates(tree);
    }

    /**
     * TOML dates and times (read as such, {@link POJONode}s of java.time values) become POJONodes of
     * their literal text: a value of no scenario key's type, which each key's type check refuses
     * with its own rule, and which prints without a java.time serializer.
     */
    static JsonNode convertDates(JsonNode node) {
        if (node instanceof POJONode p) {
            return new POJONode(String.valueOf(p.getPojo()));
        }
        if (node instanceof ObjectNode o) {
            for (Map.Entry<String, JsonNode> e : o.properties()) {
                e.setValue(convertDates(e.getValue()));
            }
        } else if (node instanceof com.fasterxml.jackson.databind.node.ArrayNode a) {
            for (int i = 0; i < a.size(); i++) {
                a.set(i, convertDates(a.get(i)));
            }
        }
        return node;
    }

    private static String where(JacksonException e) {
        return e.getLocation() == null ? "" : "at line " + e.getLocation().getLineNr() + ", column " + e.getLocation().getColumnNr();
    }

    private static String utf8(byte[] bytes, String source) {
        try {
            return StandardCharsets.UTF_8.newDecoder()
                    .onMalformedInput(CodingErrorAction.REPORT)
                    .onUnmappableCharacter(CodingErrorAction.REPORT)
                    .decode(ByteBuffer.wrap(bytes)).toString();
        } catch (CharacterCodingException e) {
            throw new ScenarioException(source, "is not valid TOML", "not UTF-8");
        }
    }

    // ---------------------------------------------------------------- --set

    /** Applies {@code KEY=VALUE} overrides to a partial scenario tree, in order (the last of a key wins). */
    public static ObjectNode withOverrides(ObjectNode partial, List<String> overrides) {
        for (String assignment : overrides) {
            applyOverride(partial, assignment);
        }
        return partial;
    }

    private static final String KEY_RULE = "must be a key such as plant.stiffness or name";

    /**
     * Sets one key of a partial scenario tree (spec/CLI.md, "--set KEY=VALUE"). KEY is
     * {@code SECTION.KEY} or a top-level key such as {@code name}; spaces around the key, the
     * {@code =} and the value are ignored. VALUE is read by {@link #parseValue}. A whole section
     * cannot be set.
     */
    public static void applyOverride(ObjectNode partial, String assignment) {
        int eq = assignment.indexOf('=');
        if (eq < 0) {
            throw new ScenarioException(blankTrim(assignment).isEmpty() ? "--set" : blankTrim(assignment),
                    "--set expects KEY=VALUE");
        }
        String key = blankTrim(assignment.substring(0, eq));
        String text = blankTrim(assignment.substring(eq + 1));
        String[] parts = key.split("\\.", -1);
        if (key.isEmpty()) {
            throw new ScenarioException("--set", KEY_RULE, "got '" + assignment + "'");
        }
        if (parts.length == 1) {
            if (SCHEMA.isSection(key)) {
                String example = SCHEMA.profileKeys(key).stream().findFirst().orElse(key + ".KEY");
                throw new ScenarioException(key, "set one key, such as " + example);
            }
            if (!SCHEMA.isTopLevelValue(key)) {
                throw new ScenarioException(key, KEY_RULE);
            }
            partial.set(key, parseValue(key, text));
            return;
        }
        if (parts.length != 2 || parts[0].isEmpty() || parts[1].isEmpty()) {
            throw new ScenarioException(key, KEY_RULE);
        }
        if (SCHEMA.isTopLevelValue(parts[0])) {
            throw new ScenarioException(parts[0], "is not a table", "cannot set " + key);
        }
        if (!SCHEMA.isSection(parts[0])) { // named as given, with the closest key, as the Python tool does
            throw new ScenarioException(key, SCHEMA.unknownKeyRule(key));
        }
        JsonNode section = partial.get(parts[0]);
        ObjectNode node;
        if (section == null) {
            node = partial.putObject(parts[0]);
        } else if (section.isObject()) {
            node = (ObjectNode) section;
        } else {
            throw new ScenarioException(parts[0], "must be a table", "got " + ScenarioSchema.describe(section));
        }
        node.set(parts[1], parseValue(key, text));
    }

    /** {@code s} without the spaces, tabs and line breaks around it (what --set ignores; nothing else). */
    static String blankTrim(String s) {
        int b = 0;
        int e = s.length();
        while (b < e && " \t\r\n".indexOf(s.charAt(b)) >= 0) {
            b++;
        }
        while (e > b && " \t\r\n".indexOf(s.charAt(e - 1)) >= 0) {
            e--;
        }
        return s.substring(b, e);
    }

    /** What a --set value may be in this implementation (spec/CLI.md, "--set in the ports"). */
    static final String SET_RULE = "a --set value here is a number, true, false, a \"string\", a 'string' or a flat list of them";
    private static final Pattern JSON_NUMBER = Pattern.compile("-?(0|[1-9][0-9]*)(\\.[0-9]+)?([eE][+-]?[0-9]+)?");
    private static final Pattern LITERAL = Pattern.compile("'([^'\r\n]*)'");

    /**
     * A command-line value by the ports' rule (spec/CLI.md): {@code true}, {@code false}, a JSON
     * number, a JSON string, a single-quoted string, or a JSON array of numbers, booleans and
     * strings; any other value that starts with a quote, a bracket or a brace is an error of
     * {@code key}; anything else is the bare string.
     */
    static JsonNode parseValue(String key, String text) {
        if (text.equals("true") || text.equals("false") || JSON_NUMBER.matcher(text).matches()
                || text.startsWith("\"") || text.startsWith("[")) {
            JsonNode v;
            try {
                v = JSON.readTree(text);
            } catch (JacksonException e) {
                v = null;
            }
            boolean ok = v != null && (v.isValueNode() && !hasSurrogate(v) || v.isArray());
            for (JsonNode item : ok && v.isArray() ? v : JsonNodeFactory.instance.arrayNode()) {
                ok &= item.isValueNode() && !item.isNull() && !hasSurrogate(item);
            }
            if (!ok || v.isNull()) {
                throw new ScenarioException(key, SET_RULE, "got " + text.replaceAll("[\r\n]+", " "));
            }
            return v;
        }
        Matcher m = LITERAL.matcher(text);
        if (m.matches()) {
            return TextNode.valueOf(m.group(1));
        }
        if (text.startsWith("'") || text.startsWith("{")) {
            throw new ScenarioException(key, SET_RULE, "got " + text.replaceAll("[\r\n]+", " "));
        }
        return TextNode.valueOf(text);
    }

    /** Whether a text node holds half of a surrogate pair (an escape of no character, such as "\\ud800"). */
    private static boolean hasSurrogate(JsonNode v) {
        return v.isTextual() && v.textValue().codePoints().anyMatch(c -> c >= 0xD800 && c <= 0xDFFF);
    }

    // ---------------------------------------------------------------- resolving and building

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
        SCHEMA.check(tree);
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

    /**
     * A resolved scenario tree as TOML: the top-level keys, then one table per section, each key
     * with its unit from the schema as a comment. It reads back to the same tree.
     */
    public static String toToml(ObjectNode tree) {
        StringBuilder sb = new StringBuilder();
        List<String> sections = new ArrayList<>();
        for (Map.Entry<String, JsonNode> e : tree.properties()) {
            if (e.getValue().isObject()) {
                sections.add(e.getKey());
            } else {
                sb.append(e.getKey()).append(" = ").append(tomlValue(e.getValue())).append('\n');
            }
        }
        for (String section : sections) {
            sb.append('\n').append('[').append(section).append("]\n");
            for (Map.Entry<String, JsonNode> e : tree.get(section).properties()) {
                String line = e.getKey() + " = " + tomlValue(e.getValue());
                JsonNode prop = SCHEMA.property(section + "." + e.getKey());
                String unit = prop == null ? "" : prop.path("x-unit").asText();
                sb.append(line);
                if (!unit.isEmpty()) {
                    sb.append(" ".repeat(Math.max(1, 28 - line.length()))).append("# [").append(unit).append(']');
                }
                sb.append('\n');
            }
        }
        return sb.toString();
    }

    private static String tomlValue(JsonNode v) {
        if (v.isArray()) {
            List<String> items = new ArrayList<>();
            v.forEach(item -> items.add(tomlValue(item)));
            return "[" + String.join(", ", items) + "]";
        }
        if (v.isTextual()) {
            StringBuilder sb = new StringBuilder("\"");
            for (char c : v.textValue().toCharArray()) {
                switch (c) {
                    case '"' -> sb.append("\\\"");
                    case '\\' -> sb.append("\\\\");
                    case '\n' -> sb.append("\\n");
                    case '\t' -> sb.append("\\t");
                    case '\r' -> sb.append("\\r");
                    default -> {
                        if (c < 0x20 || c == 0x7f) {
                            sb.append(String.format(Locale.ROOT, "\\u%04X", (int) c));
                        } else {
                            sb.append(c);
                        }
                    }
                }
            }
            return sb.append('"').toString();
        }
        if (v.isIntegralNumber() || v.isBoolean()) {
            return v.asText();
        }
        if (v.isNumber()) {
            double d = v.doubleValue();
            return Double.isNaN(d) ? "nan" : Double.isInfinite(d) ? (d > 0 ? "inf" : "-inf") : Double.toString(d);
        }
        throw new IllegalArgumentException("no TOML form for " + v);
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
}
