package org.flexarm;

import com.fasterxml.jackson.core.util.DefaultIndenter;
import com.fasterxml.jackson.core.util.DefaultPrettyPrinter;
import com.fasterxml.jackson.core.util.Separators;
import com.fasterxml.jackson.databind.ObjectWriter;
import com.fasterxml.jackson.databind.json.JsonMapper;

import java.io.IOException;
import java.io.PrintStream;
import java.io.UncheckedIOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.Locale;

/**
 * The command line (SEMANTICS.md, "Command line").
 *
 * <pre>
 * flexarm run [SCENARIO] [--set KEY=VALUE ...] [--out DIR]
 * flexarm scenario show [SCENARIO] [--set KEY=VALUE ...]
 * flexarm scenario validate [SCENARIO] [--set KEY=VALUE ...]
 * </pre>
 *
 * Exit status: 0 ok; 2 invalid input (nothing written); 3 run stopped (outputs still written);
 * 1 anything else.
 */
public final class Main {
    public static final int EXIT_OK = 0;
    public static final int EXIT_FAILURE = 1;
    public static final int EXIT_INVALID = 2;
    public static final int EXIT_STOPPED = 3;

    static final String USAGE = String.join("\n",
            "usage: flexarm run [SCENARIO] [--set KEY=VALUE ...] [--out DIR]",
            "       flexarm scenario show [SCENARIO] [--set KEY=VALUE ...]",
            "       flexarm scenario validate [SCENARIO] [--set KEY=VALUE ...]",
            "",
            "SCENARIO is a .toml or .json file; without it the embedded benchmark is used.",
            "--set KEY=VALUE  override one dotted key before validation, e.g. --set plant.stiffness=10",
            "                 or --set reference.amplitudes=[0.5,0.2] (repeatable)",
            "--out DIR        output folder for trace.csv and summary.json (default: out/<scenario name>)",
            "exit status: 0 ok, 2 invalid input, 3 run stopped (diverged or safety limit), 1 other error");

    /** Pretty JSON in the style of the spec's files: "key": value, one list entry per line. */
    static final ObjectWriter JSON_OUT = JsonMapper.builder().build().writer(
            new DefaultPrettyPrinter(Separators.createDefaultInstance()
                    .withObjectFieldValueSpacing(Separators.Spacing.AFTER)
                    .withArrayEmptySeparator("")
                    .withObjectEmptySeparator(""))
                    .withArrayIndenter(new DefaultIndenter("  ", "\n"))
                    .withObjectIndenter(new DefaultIndenter("  ", "\n")));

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

    /** A usage error. */
    private static final class UsageException extends RuntimeException {
        private static final long serialVersionUID = 1L;

        UsageException(String message) {
            super(message);
        }
    }

    /** The parsed arguments of a sub-command. */
    private record Options(String scenario, List<String> sets, String outDir) {
    }

    /** Runs the command line and returns the exit status; never calls {@link System#exit}. */
    public int run(String... args) {
        try {
            if (args.length == 0) {
                throw new UsageException("missing command");
            }
            String command = args[0];
            List<String> rest = List.of(args).subList(1, args.length);
            switch (command) {
                case "-h", "--help", "help" -> {
                    out.println(USAGE);
                    return EXIT_OK;
                }
                case "run" -> {
                    return runCommand(parse(rest, true));
                }
                case "scenario" -> {
                    if (rest.isEmpty()) {
                        throw new UsageException("scenario: expected 'show' or 'validate'");
                    }
                    String sub = rest.get(0);
                    Options options = parse(rest.subList(1, rest.size()), false);
                    return switch (sub) {
                        case "show" -> showCommand(options);
                        case "validate" -> validateCommand(options);
                        default -> throw new UsageException("scenario: unknown sub-command '" + sub + "'");
                    };
                }
                default -> throw new UsageException("unknown command '" + command + "'");
            }
        } catch (HelpRequested e) {
            out.println(USAGE);
            return EXIT_OK;
        } catch (UsageException e) {
            err.println("flexarm: " + e.getMessage());
            err.println(USAGE);
            return EXIT_INVALID;
        } catch (ScenarioException e) {
            err.println("flexarm: invalid scenario: " + e.getMessage());
            return EXIT_INVALID;
        } catch (IOException | UncheckedIOException e) {
            err.println("flexarm: " + e);
            return EXIT_FAILURE;
        } catch (RuntimeException | OutOfMemoryError e) {
            err.println("flexarm: internal error: " + e);
            return EXIT_FAILURE;
        }
    }

    private static final class HelpRequested extends RuntimeException {
        private static final long serialVersionUID = 1L;
    }

    private static Options parse(List<String> args, boolean allowOut) {
        String scenario = null;
        String outDir = null;
        List<String> sets = new ArrayList<>();
        for (int i = 0; i < args.size(); i++) {
            String a = args.get(i);
            if (a.equals("-h") || a.equals("--help")) {
                throw new HelpRequested();
            } else if (a.equals("--set")) {
                if (i + 1 >= args.size()) {
                    throw new UsageException("--set needs KEY=VALUE");
                }
                sets.add(args.get(++i));
            } else if (a.startsWith("--set=")) {
                sets.add(a.substring("--set=".length()));
            } else if (allowOut && a.equals("--out")) {
                if (i + 1 >= args.size()) {
                    throw new UsageException("--out needs a folder");
                }
                outDir = args.get(++i);
            } else if (allowOut && a.startsWith("--out=")) {
                outDir = a.substring("--out=".length());
            } else if (a.startsWith("-") && a.length() > 1) {
                throw new UsageException("unknown option '" + a + "'");
            } else if (scenario == null) {
                scenario = a;
            } else {
                throw new UsageException("more than one scenario given ('" + scenario + "', '" + a + "')");
            }
        }
        return new Options(scenario, sets, outDir);
    }

    private Scenario load(Options options) {
        if (options.scenario() == null) {
            return ScenarioLoader.benchmark(options.sets());
        }
        return ScenarioLoader.load(workingDir.resolve(options.scenario()), options.sets());
    }

    private int runCommand(Options options) throws IOException {
        Scenario scenario = load(options);
        Trace trace = Simulator.simulate(scenario);
        Summary summary = trace.summary();

        Path dir = options.outDir() != null
                ? workingDir.resolve(options.outDir())
                : workingDir.resolve("out").resolve(scenario.name());
        Files.createDirectories(dir);
        Path traceFile = dir.resolve("trace.csv");
        Path summaryFile = dir.resolve("summary.json");
        TraceCsv.write(trace, traceFile);
        AtomicFiles.write(summaryFile, w -> {
            w.write(JSON_OUT.writeValueAsString(summary.toMap()));
            w.write('\n');
        });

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
        out.println("wrote      " + traceFile + ", " + summaryFile);
        return summary.status().stopped() ? EXIT_STOPPED : EXIT_OK;
    }

    private int showCommand(Options options) throws IOException {
        Scenario scenario = load(options);
        out.println(JSON_OUT.writeValueAsString(ScenarioLoader.toTree(scenario)));
        return EXIT_OK;
    }

    private int validateCommand(Options options) {
        Scenario scenario = load(options);
        String source = options.scenario() == null ? "embedded benchmark" : options.scenario();
        out.println(String.format(Locale.ROOT, "%s: valid (scenario %s, %d steps of %s s)",
                source, scenario.name(), scenario.sim().steps(), scenario.sim().dt()));
        return EXIT_OK;
    }
}
