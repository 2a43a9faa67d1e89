package org.flexarm;

import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Iterator;
import java.util.List;
import java.util.stream.Stream;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

/** The temporary-folder-then-swap publishing of spec/CLI.md, "Publishing output". */
class OutputFolderTest {
    private static final long PID = OutputFolder.PID;

    static List<String> listing(Path dir) throws IOException {
        try (Stream<Path> s = Files.list(dir)) {
            return s.map(p -> p.getFileName().toString()).sorted().toList();
        }
    }

    private static void publish(Path dir, String traceText, String summaryText) throws IOException {
        try (OutputFolder f = OutputFolder.create(dir)) {
            f.write("trace.csv", w -> w.write(traceText));
            f.write("summary.json", w -> w.write(summaryText));
            f.publish();
        }
    }

    @Test
    void publishesAWholeFolderAndLeavesNothingBehind(@TempDir Path tmp) throws IOException {
        Path dir = tmp.resolve("nested").resolve("res");
        publish(dir, "one\n", "{\"run\": 1}\n");
        assertEquals(List.of("summary.json", "trace.csv"), listing(dir));
        Files.writeString(dir.resolve("plot.png"), "old plot");
        publish(dir, "two\n", "{\"run\": 2}\n");
        assertEquals(List.of("summary.json", "trace.csv"), listing(dir), "the old run's files are gone");
        assertEquals("two\n", Files.readString(dir.resolve("trace.csv")));
        assertEquals(List.of("res"), listing(dir.getParent()), "no temporary or old folder left");
    }

    /** A link planted at a temporary name is neither followed nor removed; another name is used. */
    @Test
    void plantedLinkAtTheTemporaryNameIsNotFollowed(@TempDir Path tmp) throws IOException {
        Path victim = Files.createDirectory(tmp.resolve("victim"));
        Files.writeString(victim.resolve("keep.txt"), "precious");
        Path dir = tmp.resolve("res");
        Files.createSymbolicLink(tmp.resolve(".res.tmp-" + PID + "-aaaa"), victim);
        Files.createSymbolicLink(tmp.resolve(".res.tmp-" + PID + "-bbbb"), tmp.resolve("nowhere"));
        Iterator<String> names = List.of("aaaa", "bbbb", "cccc", "dddd", "eeee").iterator();
        try (OutputFolder f = OutputFolder.create(dir, names::next)) {
            assertEquals(tmp.resolve(".res.tmp-" + PID + "-cccc"), f.temporary());
            f.write("trace.csv", w -> w.write("t\n"));
            f.write("summary.json", w -> w.write("{}\n"));
            f.publish();
        }
        assertEquals(List.of("keep.txt"), listing(victim));
        assertEquals("precious", Files.readString(victim.resolve("keep.txt")));
        assertTrue(Files.isSymbolicLink(tmp.resolve(".res.tmp-" + PID + "-aaaa")));
        assertTrue(Files.isSymbolicLink(tmp.resolve(".res.tmp-" + PID + "-bbbb")));
        assertFalse(Files.exists(tmp.resolve("nowhere")));
        assertEquals(List.of("summary.json", "trace.csv"), listing(dir));
        assertFalse(Files.isSymbolicLink(dir));
    }

    /** A link planted inside the temporary folder is not written through: the write fails, the target stays. */
    @Test
    void plantedLinkInsideTheTemporaryFolderIsNotWrittenThrough(@TempDir Path tmp) throws IOException {
        Path victim = Files.writeString(tmp.resolve("victim.txt"), "precious");
        Path dir = tmp.resolve("res");
        try (OutputFolder f = OutputFolder.create(dir)) {
            Files.createSymbolicLink(f.temporary().resolve("trace.csv"), victim);
            assertThrows(java.nio.file.FileAlreadyExistsException.class, () -> f.write("trace.csv", w -> w.write("x")));
        }
        assertEquals("precious", Files.readString(victim));
        assertEquals(List.of("victim.txt"), listing(tmp), "temporary folder removed, nothing published");
    }

    /** Names taken beside DIR (planted links at the old-folder name too) are skipped when swapping. */
    @Test
    void takenNameAsideIsSkipped(@TempDir Path tmp) throws IOException {
        Path dir = tmp.resolve("res");
        publish(dir, "old\n", "{}\n");
        Path elsewhere = Files.createDirectory(tmp.resolve("elsewhere"));
        Files.createSymbolicLink(tmp.resolve(".res.old-" + PID + "-bbbb"), elsewhere);
        Files.writeString(tmp.resolve(".res.old-" + PID + "-cccc"), "a file");
        Iterator<String> names = List.of("aaaa", "bbbb", "cccc", "dddd", "eeee", "ffff").iterator();
        try (OutputFolder f = OutputFolder.create(dir, names::next)) {
            f.write("trace.csv", w -> w.write("new\n"));
            f.write("summary.json", w -> w.write("{}\n"));
            f.publish();
        }
        assertEquals("new\n", Files.readString(dir.resolve("trace.csv")));
        assertEquals(List.of(".res.old-" + PID + "-bbbb", ".res.old-" + PID + "-cccc", "elsewhere", "res"), listing(tmp));
        assertEquals(List.of(), listing(elsewhere));
    }

    /** A failed write removes the temporary folder and publishes nothing; the old run stays. */
    @Test
    void failureRemovesTheTemporaryFolder(@TempDir Path tmp) throws IOException {
        Path dir = tmp.resolve("res");
        publish(dir, "old\n", "{}\n");
        IOException e = assertThrows(IOException.class, () -> {
            try (OutputFolder f = OutputFolder.create(dir)) {
                f.write("trace.csv", w -> w.write("new\n"));
                f.write("summary.json", w -> {
                    w.write("{");
                    throw new IOException("No space left on device");
                });
                f.publish();
            }
        });
        assertEquals("No space left on device", e.getMessage());
        assertEquals(List.of("res"), listing(tmp));
        assertEquals("old\n", Files.readString(dir.resolve("trace.csv")));
    }

    @Test
    void refusesFoldersThatAreNotFlexarms(@TempDir Path tmp) throws IOException {
        Path dir = Files.createDirectory(tmp.resolve("res"));
        OutputFolder.checkTarget(dir, "res"); // empty: fine
        Files.writeString(dir.resolve("trace.csv"), "x");
        Files.writeString(dir.resolve("a.png"), "x");
        OutputFolder.checkTarget(dir, "res");
        Files.writeString(dir.resolve("notes.txt"), "mine");
        ScenarioException e = assertThrows(ScenarioException.class, () -> OutputFolder.checkTarget(dir, "res"));
        assertEquals("res", e.key());
        Files.delete(dir.resolve("notes.txt"));
        Files.createDirectory(dir.resolve("sub"));
        assertThrows(ScenarioException.class, () -> OutputFolder.checkTarget(dir, "res"));
        Files.delete(dir.resolve("sub"));
        Files.delete(dir.resolve("a.png"));
        Files.createSymbolicLink(dir.resolve("a.png"), tmp.resolve("elsewhere.png"));
        assertThrows(ScenarioException.class, () -> OutputFolder.checkTarget(dir, "res"), "a link named like an output");
        Path file = Files.writeString(tmp.resolve("file"), "x");
        assertThrows(ScenarioException.class, () -> OutputFolder.checkTarget(file, "file"));
        Path link = Files.createSymbolicLink(tmp.resolve("link"), Files.createDirectory(tmp.resolve("real")));
        assertThrows(ScenarioException.class, () -> OutputFolder.checkTarget(link, "link"));
        OutputFolder.checkTarget(tmp.resolve("absent"), "absent");
    }

    /** The folder a run killed by SIGKILL left is removed by the next run; nothing else is. */
    @Test
    void aKilledRunsFolderIsRemovedByTheNextRunAndNothingElse(@TempDir Path tmp) throws Exception {
        Process p = new ProcessBuilder("true").start();
        p.waitFor();
        long dead = p.pid();
        Path victim = Files.createDirectory(tmp.resolve("victim"));
        Files.writeString(victim.resolve("trace.csv"), "precious");
        List<String> gone = List.of(".res.tmp-" + dead + "-0a1b", ".res.old-" + dead + "-x_y-1");
        List<String> kept = List.of(".res.tmp-" + PID + "-0a1b", ".res.tmp-" + dead, ".res.tmp-" + dead + "-notes",
                ".other.tmp-" + dead + "-0a1b");
        for (String n : java.util.stream.Stream.concat(gone.stream(), kept.stream()).toList()) {
            Files.createDirectory(tmp.resolve(n));
            Files.writeString(tmp.resolve(n).resolve("trace.csv"), "old");
        }
        Files.writeString(tmp.resolve(".res.tmp-" + dead + "-notes").resolve("notes.txt"), "mine");
        Files.createSymbolicLink(tmp.resolve(".res.tmp-" + dead + "-link"), victim);
        publish(tmp.resolve("res"), "new\n", "{}\n");
        for (String n : gone) {
            assertFalse(Files.exists(tmp.resolve(n), java.nio.file.LinkOption.NOFOLLOW_LINKS), n);
        }
        for (String n : kept) {
            assertTrue(Files.isDirectory(tmp.resolve(n)), n);
        }
        assertTrue(Files.isSymbolicLink(tmp.resolve(".res.tmp-" + dead + "-link")));
        assertEquals("precious", Files.readString(victim.resolve("trace.csv")));
        assertEquals("new\n", Files.readString(tmp.resolve("res").resolve("trace.csv")));
    }
}
