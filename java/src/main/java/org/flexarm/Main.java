package org.flexarm;

import com.fasterxml.jackson.core.util.DefaultIndenter;
import com.fasterxml.jackson.core.util.DefaultPrettyPrinter;
import com.fasterxml.jackson.core.util.Separators;
import com.fasterxml.jackson.databind.ObjectWriter;
import com.fasterxml.jackson.databind.json.JsonMapper;
import com.fasterxml.jackson.databind.node.ObjectNode;

import java.io.IOException;
import java.io.InputStream;
import java.io.PrintStream;
import java.io.UncheckedIOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.LinkOption;
import java.nio.file.Path;
import java.security.MessageDigest;
import java.security.NoSuchAlgorithmException;
import java.util.ArrayList;
import java.util.HexFormat;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import java.util.Properties;

/**
 * The command line, as spec/CLI.md states it for every flexarm tool.
 *
 * <pre>
 * flexarm run [SCENARIO] [--set KEY=VALUE ...] [--out DIR] [--no-plots]
 * flexarm scenario list
 * flexarm scenario show [SCENARIO] [--set KEY=VALUE ...]
 * flexarm scenario validate SCENARIO [SCENARIO ...] [--set KEY=VALUE ...]
 * flexarm --help | -h
 * </pre>
 *
 * SCENARIO is a .toml or .json file, or the name of a built-in scenario (a file of that name wins);
 * none means {@code benchmark}. Exit status: 0 ok; 1 an environment failure (nothing published);
 * 2 invalid input or usage (one line on stderr, nothing written); 3 the run stopped (its outputs are
 * published); 130 and 143 when interrupted by SIGINT and SIGTERM (nothing published, no temporary
 * folder left).
 */
public final class Main {
    public static final int EXIT_OK = 0;
    public static final int EXIT_FAILURE = 1;
    public static final int EXIT_INVALID = 2;
    public static final int EXIT_STOPPED = 3;

    static final String USAGE = String.join("\n",
            "usage: flexarm run [SCENARIO] [--set KEY=VALUE ...] [--out DIR] [--no-plots]",
            "       flexarm scenario list",
            "       flexarm scenario show [SCENARIO] [--set KEY=VALUE ...]",
            "       flexarm scenario validate SCENARIO [SCENARIO ...] [--set KEY=VALUE ...]",
            "       flexarm --help",
            "",
            "SCENARIO         a .toml or .json file, or a built-in scenario name (see 'scenario list');",
            "                 a file of that name wins; none means the built-in benchmark; validate takes",
            "                 several: one line each, 'SCENARIO: valid' or 'SCENARIO: invalid: KEY: RULE',",
            "                 exit 2 if any is invalid",
            "--set KEY=VALUE  set one key before validation: SECTION.KEY or name/description; VALUE is",
            "                 a TOML value (10, 1e-3, [0.5, 0.2], \"text\", true) or else a bare string",
            "--out DIR        output folder for trace.csv, summary.json, scenario.toml and scenario.json",
            "                 (default: out/<scenario name>,",
            "                 with --set out/<scenario name>-<first 8 hex digits of the SHA-256 of the",
            "                 --set texts joined by line feeds>); flexarm replaces it whole and refuses",
            "                 one that holds files other than flexarm's outputs",
            "--no-plots       accepted for compatibility; this tool draws no plots",
            "exit status: 0 ok, 1 environment failure, 2 invalid input or usage,",
            "             3 run stopped (diverged or safety limit), 130/143 interrupted (SIGINT/SIGTERM)");

    /** Pretty JSON in the style of the spec's files: "key": value, one list entry per line. */
    static final ObjectWriter JSON_OUT = JsonMapper.builder().build().writer(
            new DefaultPrettyPrinter(Separators.createDefaultInstance()
                    .withObjectFieldValueSpacing(Separators.Spacing.AFTER)
                    .withArrayEmptySeparator("")
                    .withObjectEmptySeparator(""))
                    .withArrayIndenter(new DefaultIndenter("  ", "\n"))
                    .withObjectIndenter(new DefaultIndenter("  ", "\n")));

    /** The name this tool gives itself in a run folder's provenance (spec/CLI.md). */
    static final String TOOL = "flexarm-java";

    /** flexarm's version, as the build wrote it into version.properties (the project's version). */
    static final String VERSION = buildProperty("version");

    /** The commit the jar was built from (40 hex digits), or null when the build did not know it. */
    static final String COMMIT = commitOrNull(buildProperty("commit"));

    static String commitOrNull(String commit) {
        return commit != null && commit.matches("[0-9a-f]{40}") ? commit : null;
    }

    private static String buildProperty(String key) {
        Properties p = new Properties();
        try (InputStream in = Main.class.getResourceAsStream("version.properties")) {
            if (in == null) {
                throw new IllegalStateException("resource missing from the build: org/flexarm/version.properties");
            }
            p.load(in);
        } catch (IOException e) {
            throw new UncheckedIOException("cannot read resource version.properties", e);
        }
        return p.getProperty(key);
    }

    private final Path workingDir;
    private final PrintStream out;
    private final PrintStream err;

    /**
     * @param workingDir folder that relative paths (SCENARIO, --out, the default out/) resolve against
     * @param out        standard output
     * @param err        standard error
     */
    public Main(Path workingDir, PrintStream out, PrintStream err) {
        this.workingDir = workingDir;
        this.out = out;
        this.err = err;
    }

    public static void main(String[] args) {
        int code = new Main(Path.of("").toAbsolutePath(), System.out, System.err).run(args);
        System.out.flush();
        System.exit(code);
    }

    /** A usage error (exit status 2). */
    private static final class UsageException extends RuntimeException {
        private static final long serialVersionUID = 1L;

        UsageException(String message) {
            super(message);
        }
    }

    private static final class HelpRequested extends RuntimeException {
        private static final long serialVersionUID = 1L;
    }

    /** The parsed arguments of a command. */
    private record Options(String scenario, List<String> sets, String outDir, List<String> more) {
    }

    /** Which options a command takes. */
    private enum Kind { RUN, SHOW, VALIDATE }

    /** Runs the command line and returns the exit status; never calls {@link System#exit}. */
    public int run(String... args) {
        try {
            if (args.length == 0) {
                throw new UsageException("missing command: run or scenario");
            }
            String command = args[0];
            List<String> rest = List.of(args).subList(1, args.length);
            switch (command) {
                case "-h", "--help" -> {
                    out.println(USAGE);
                    return EXIT_OK;
                }
                case "run" -> {
                    return runCommand(parse(rest, Kind.RUN), List.of(args));
                }
                case "scenario" -> {
                    if (rest.isEmpty()) {
                        throw new UsageException("scenario: missing sub-command: list, show or validate");
                    }
                    String sub = rest.get(0);
                    List<String> subArgs = rest.subList(1, rest.size());
                    return switch (sub) {
                        case "list" -> listCommand(subArgs);
                        case "show" -> showCommand(parse(subArgs, Kind.SHOW));
                        case "validate" -> validateCommand(parse(subArgs, Kind.VALIDATE));
                        case "-h", "--help" -> throw new HelpRequested();
                        default -> throw new UsageException("scenario: unknown sub-command '" + sub + "'"
                                + Suggest.didYouMean(sub, List.of("list", "show", "validate")));
                    };
                }
                default -> throw new UsageException("unknown command '" + command + "'"
                        + Suggest.didYouMean(command, List.of("run", "scenario")));
            }
        } catch (HelpRequested e) {
            out.println(USAGE);
            return EXIT_OK;
        } catch (UsageException e) {
            err.println(oneLine("flexarm: " + e.getMessage() + " (see flexarm --help)"));
            return EXIT_INVALID;
        } catch (ScenarioException e) {
            err.println(oneLine("flexarm: " + e.getMessage()));
            return EXIT_INVALID;
        } catch (IOException | UncheckedIOException e) {
            if (!OutputFolder.isInterrupted()) { // else the shutdown hook is cleaning up after a signal
                err.println(oneLine("flexarm: cannot write the outputs, nothing published: " + e));
            }
            return EXIT_FAILURE;
        } catch (RuntimeException | OutOfMemoryError e) {
            err.println(oneLine("flexarm: internal error: " + e));
            return EXIT_FAILURE;
        }
    }

    /** Messages are one line on stderr (spec/CLI.md). */
    private static String oneLine(String message) {
        return message.replaceAll("\\s*[\\r\\n]+\\s*", " ").trim();
    }

    private static Options parse(List<String> args, Kind kind) {
        String scenario = null;
        String outDir = null;
        List<String> sets = new ArrayList<>();
        List<String> more = new ArrayList<>();
        boolean optionsEnd = false;
        for (int i = 0; i < args.size(); i++) {
            String a = args.get(i);
            if (!optionsEnd && a.startsWith("-") && a.length() > 1) {
                if (a.equals("--")) {
                    optionsEnd = true;
                } else if (a.equals("-h") || a.equals("--help")) {
                    throw new HelpRequested();
                } else if (a.equals("--set")) {
                    sets.add(value(args, ++i, "--set", "KEY=VALUE"));
                } else if (a.startsWith("--set=")) {
                    sets.add(nonEmpty(a.substring("--set=".length()), "--set", "KEY=VALUE"));
                } else if (kind == Kind.RUN && a.equals("--out")) {
                    outDir = value(args, ++i, "--out", "a folder");
                } else if (kind == Kind.RUN && a.startsWith("--out=")) {
                    outDir = nonEmpty(a.substring("--out=".length()), "--out", "a folder");
                } else if (kind == Kind.RUN && a.equals("--no-plots")) {
                    // accepted by every flexarm tool; this one draws no plots
                } else {
                    throw new UsageException("unknown option '" + a + "'");
                }
            } else if (scenario == null) {
                scenario = a;
            } else if (kind == Kind.VALIDATE) {
                more.add(a);
            } else {
                throw new UsageException("more than one scenario given ('" + scenario + "', '" + a + "')");
            }
        }
        if (kind == Kind.VALIDATE && scenario == null) {
            throw new UsageException("scenario validate: missing SCENARIO");
        }
        return new Options(scenario, sets, outDir, more);
    }

    private static String value(List<String> args, int i, String option, String what) {
        if (i >= args.size() || (args.get(i).startsWith("-") && args.get(i).length() > 1)) {
            throw new UsageException(option + " needs " + what);
        }
        return nonEmpty(args.get(i), option, what);
    }

    private static String nonEmpty(String v, String option, String what) {
        if (v.isEmpty()) {
            throw new UsageException(option + " needs " + what);
        }
        return v;
    }

    /**
     * The partial scenario tree SCENARIO names: a file if a file of that name exists (it must then
     * be a regular .toml or .json file; a FIFO or device is refused), else a built-in scenario of
     * that name. A folder of a built-in's name (such as out/soft_joint seen from out/) does not
     * hide the built-in.
     */
    private ObjectNode scenarioTree(String arg) {
        if (arg == null) {
            return ScenarioLoader.builtinTree("benchmark");
        }
        Path path = workingDir.resolve(arg);
        boolean builtin = ScenarioLoader.isBuiltin(arg);
        if (Files.exists(path, LinkOption.NOFOLLOW_LINKS) && !(builtin && Files.isDirectory(path))) {
            return ScenarioLoader.readTree(path, arg);
        }
        if (builtin) {
            return ScenarioLoader.builtinTree(arg);
        }
        String lower = arg.toLowerCase(Locale.ROOT);
        if (lower.endsWith(".toml") || lower.endsWith(".json")) {
            return ScenarioLoader.readTree(path, arg); // names the missing file
        }
        throw new ScenarioException(arg, "is neither a scenario file (.toml or .json) nor a built-in scenario"
                + Suggest.didYouMean(arg, ScenarioLoader.builtinNames()),
                "built-in: " + String.join(", ", ScenarioLoader.builtinNames()));
    }

    private Scenario load(Options options) {
        return load(options.scenario(), options.sets());
    }

    private Scenario load(String scenario, List<String> sets) {
        return ScenarioLoader.fromTree(ScenarioLoader.withOverrides(scenarioTree(scenario), sets));
    }

    /**
     * The default DIR (spec/CLI.md, "Publishing output"): {@code out/<name>}, or with {@code --set}
     * {@code out/<name>-<hash>}, the hash the first 8 hex digits of the SHA-256 of the {@code --set}
     * texts as given, UTF-8, joined by a line feed.
     */
    static String defaultOutDir(String name, List<String> sets) {
        if (sets.isEmpty()) {
            return "out/" + name;
        }
        byte[] digest;
        try {
            digest = MessageDigest.getInstance("SHA-256").digest(String.join("\n", sets).getBytes(StandardCharsets.UTF_8));
        } catch (NoSuchAlgorithmException e) {
            throw new IllegalStateException("every Java platform has SHA-256", e);
        }
        return "out/" + name + "-" + HexFormat.of().formatHex(digest, 0, 4);
    }

    /**
     * What ran (spec/CLI.md, "Publishing output"): the scenario and the overrides as given, the
     * tool, its version, the commit the jar was built from (null when unknown), the command line,
     * the tool's name first.
     */
    static Map<String, Object> provenance(Options options, List<String> argv) {
        List<String> command = new ArrayList<>();
        command.add(TOOL);
        command.addAll(argv);
        Map<String, Object> m = new LinkedHashMap<>();
        m.put("scenario", options.scenario() != null ? options.scenario() : "benchmark");
        m.put("overrides", List.copyOf(options.sets()));
        m.put("tool", TOOL);
        m.put("implementation", "java");
        m.put("version", VERSION);
        m.put("commit", COMMIT);
        m.put("command", command);
        return m;
    }

    private int runCommand(Options options, List<String> argv) throws IOException {
        Scenario scenario = load(options);
        String shown = options.outDir() != null ? options.outDir() : defaultOutDir(scenario.name(), options.sets());
        Path dir = workingDir.resolve(shown).toAbsolutePath().normalize();
        if (dir.getFileName() == null || dir.getParent() == null) {
            throw new ScenarioException(shown, "output folder must be a folder flexarm can replace, not a root");
        }
        OutputFolder.checkTarget(dir, shown);

        Trace trace = Simulator.simulate(scenario);
        Summary summary = trace.summary();
        Map<String, Object> summaryMap = summary.toMap();
        summaryMap.put("provenance", provenance(options, argv));
        // The resolved scenario, every key of this tool's profile; each file reads back as this scenario.
        ObjectNode resolved = ScenarioLoader.toTree(scenario);
        try (OutputFolder folder = OutputFolder.create(dir)) {
            folder.write("trace.csv", w -> TraceCsv.write(trace, w));
            folder.write("summary.json", w -> {
                w.write(JSON_OUT.writeValueAsString(summaryMap));
                w.write('\n');
            });
            folder.write("scenario.toml", w -> w.write(ScenarioLoader.toToml(resolved)));
            folder.write("scenario.json", w -> {
                w.write(JSON_OUT.writeValueAsString(resolved));
                w.write('\n');
            });
            folder.publish();
            folder.warnings().forEach(m -> err.println(oneLine("flexarm: warning: " + m)));
        }

        out.println(String.format(Locale.ROOT, "scenario   %s", scenario.name()));
        if (summary.status().stopped()) {
            out.println(String.format(Locale.ROOT, "status     %s: %s at t = %s",
                    summary.status().wireName(), summary.reason(), summary.stopTime()));
        } else {
            out.println("status     ok");
        }
        out.println(String.format(Locale.ROOT, "steps      %d (t = 0 .. %s)", summary.steps(),
                trace.value(Trace.Column.T, trace.size() - 1)));
        out.println(String.format(Locale.ROOT, "RMS error  %.6f", summary.rmsError()));
        out.println(String.format(Locale.ROOT, "max |e|    %.6f", summary.maxAbsError()));
        out.println(String.format(Locale.ROOT, "J_hat      %.6f", summary.jHatFinal()));
        out.println(String.format(Locale.ROOT, "b_hat      %.6f", summary.bHatFinal()));
        out.println("wrote      " + shown + "/trace.csv, " + shown + "/summary.json, " + shown + "/scenario.toml, "
                + shown + "/scenario.json");
        return summary.status().stopped() ? EXIT_STOPPED : EXIT_OK;
    }

    private int listCommand(List<String> args) {
        if (!args.isEmpty()) {
            throw new UsageException("scenario list takes no arguments (got '" + args.get(0) + "')");
        }
        ScenarioLoader.builtinNames().forEach(out::println);
        return EXIT_OK;
    }

    private int showCommand(Options options) {
        Scenario scenario = load(options);
        out.print(ScenarioLoader.toToml(ScenarioLoader.toTree(scenario)));
        return EXIT_OK;
    }

    private int validateCommand(Options options) {
        if (!options.more().isEmpty()) {
            // several scenarios (spec/CLI.md): one line each on stdout, exit 2 if any is invalid
            List<String> all = new ArrayList<>();
            all.add(options.scenario());
            all.addAll(options.more());
            int status = EXIT_OK;
            for (String name : all) {
                try {
                    load(name, options.sets());
                    out.println(oneLine(name + ": valid"));
                } catch (ScenarioException e) {
                    out.println(oneLine(name + ": invalid: " + e.getMessage()));
                    status = EXIT_INVALID;
                }
            }
            return status;
        }
        load(options);
        out.println(options.scenario() + ": valid");
        return EXIT_OK;
    }
}
