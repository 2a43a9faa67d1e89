package org.flexarm;

import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.concurrent.TimeUnit;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

/**
 * The command line as a separate process, where the Java VM is what is tested: a trace larger than
 * its heap is refused before the run (spec/CLI.md, "Exit status"). Signals, concurrent runs and a
 * write that fails are the contract suite's, for every CLI (tests/cross_language/test_cli_contract.py).
 */
class ProcessTest {

    private static List<String> command(String... args) {
        List<String> cmd = new ArrayList<>(List.of(Path.of(System.getProperty("java.home"), "bin", "java").toString(),
                "-cp", System.getProperty("java.class.path"), Main.class.getName()));
        cmd.addAll(List.of(args));
        return cmd;
    }

    private static int finish(Process p) throws InterruptedException {
        if (!p.waitFor(120, TimeUnit.SECONDS)) {
            p.destroyForcibly();
            throw new AssertionError("the process did not end");
        }
        return p.exitValue();
    }

    /** A trace that would not fit in the Java VM's memory is refused before the run, with its size. */
    @Test
    void traceTooLargeForTheHeapIsRefused(@TempDir Path tmp) throws Exception {
        List<String> cmd = command("run", "--set", "sim.t_final=1000", "--out", "res");
        cmd.add(1, "-Xmx64m");
        Process p = new ProcessBuilder(cmd).directory(tmp.toFile()).redirectErrorStream(true).start();
        String output = new String(p.getInputStream().readAllBytes());
        assertEquals(Main.EXIT_INVALID, finish(p), output);
        assertTrue(output.startsWith("flexarm: sim.t_final: the trace does not fit in memory (2,000,001 samples of 13 "
                + "columns need 208.0 MB"), output);
        assertEquals(1, output.lines().count(), output);
        assertEquals(List.of(), OutputFolderTest.listing(tmp));
    }
}
