package org.flexarm;

import java.io.BufferedWriter;
import java.io.IOException;
import java.io.InterruptedIOException;
import java.io.OutputStreamWriter;
import java.io.Writer;
import java.nio.channels.Channels;
import java.nio.channels.FileChannel;
import java.nio.charset.StandardCharsets;
import java.nio.file.DirectoryStream;
import java.nio.file.FileAlreadyExistsException;
import java.nio.file.FileSystemException;
import java.nio.file.Files;
import java.nio.file.LinkOption;
import java.nio.file.NoSuchFileException;
import java.nio.file.Path;
import java.nio.file.StandardCopyOption;
import java.nio.file.StandardOpenOption;
import java.nio.file.attribute.BasicFileAttributes;
import java.security.SecureRandom;
import java.util.ArrayList;
import java.util.HexFormat;
import java.util.List;
import java.util.Set;
import java.util.concurrent.ConcurrentHashMap;
import java.util.function.Supplier;

/**
 * Publishes a run's output folder as spec/CLI.md, "Publishing output", says.
 *
 * <ul>
 * <li>DIR belongs to flexarm: if it exists it must be a real folder (not a link) holding only
 *     flexarm's outputs ({@link #isOutputName}; {@link #checkTarget}).</li>
 * <li>Every file is written into a new folder beside DIR, {@code .DIRNAME.tmp-<pid>-<random>},
 *     created exclusively (mkdir never follows a link; a name that exists is skipped); files in it
 *     are created new, never through a link. Every write, flush, sync and close is checked. First
 *     the folders that runs killed by SIGKILL left beside DIR are removed ({@link #removeLeftovers}).</li>
 * <li>{@link #publish} swaps the folder in: DIR is renamed aside ({@code .DIRNAME.old-<pid>-<random>}),
 *     the new folder is renamed to DIR, the old one is removed. Concurrent runs into one DIR
 *     leave one whole run: a rename that finds DIR taken moves it aside and tries again.</li>
 * <li>On failure ({@link #close} without publish) and on SIGINT/SIGTERM (a shutdown hook) the
 *     temporary folder is removed and nothing is published.</li>
 * </ul>
 *
 * <p>A signal that arrives during the swap itself lets the swap finish (it takes two renames)
 * and then cleans up; one that arrives before it stops the run before anything is published.
 */
final class OutputFolder implements AutoCloseable {
    /**
     * flexarm's outputs (spec/CLI.md), the names a flexarm output folder may hold: this tool's files
     * and those flexarm's other tools and commands may add, all treated as its own.
     */
    static final Set<String> OUTPUT_NAMES = Set.of("trace.csv", "trace.parquet", "summary.json", "scenario.toml",
            "scenario.json", "report.html", "analysis.json", "analysis.txt");

    /** Whether a folder's entry of this name is one of flexarm's outputs. */
    static boolean isOutputName(String name) {
        return OUTPUT_NAMES.contains(name) || (name.endsWith(".png") && name.length() > 4);
    }

    private static final SecureRandom RANDOM = new SecureRandom();
    /** This process's id, written into the names of its temporary and set-aside folders. */
    static final long PID = ProcessHandle.current().pid();
    /** The rest of a leftover's name after ".DIRNAME": kind, process id, random part. */
    private static final java.util.regex.Pattern LEFTOVER =
            java.util.regex.Pattern.compile("\\.(?:tmp|old)-([0-9]+)-[A-Za-z0-9_-]+");
    private static final Set<OutputFolder> OPEN = ConcurrentHashMap.newKeySet();
    private static volatile boolean interrupted;

    static {
        Runtime.getRuntime().addShutdownHook(new Thread(OutputFolder::interruptAll, "flexarm-cleanup"));
    }

    private final Path dir;
    private final Path parent;
    private final String dirName;
    private final Supplier<String> names;
    private final Object lock = new Object();
    private Path temp;
    private boolean published;
    private final List<Path> oldFolders = new ArrayList<>();
    private final List<String> warnings = new ArrayList<>();

    private OutputFolder(Path dir, Supplier<String> names) {
        this.dir = dir.toAbsolutePath().normalize();
        if (this.dir.getFileName() == null) {
            throw new IllegalArgumentException("no folder name in " + dir);
        }
        this.parent = this.dir.getParent();
        this.dirName = this.dir.getFileName().toString();
        this.names = names;
    }

    /** A random suffix for temporary names (48 bits, hexadecimal). */
    static String randomSuffix() {
        byte[] b = new byte[6];
        RANDOM.nextBytes(b);
        return HexFormat.of().formatHex(b);
    }

    /**
     * Refuses a DIR that flexarm may not replace: one that exists and is a link, not a folder, or
     * holds anything other than flexarm's outputs. Called before the run simulates.
     *
     * @param shown DIR as the user gave it, for the message
     * @throws ScenarioException naming DIR (exit status 2)
     */
    static void checkTarget(Path dir, String shown) {
        BasicFileAttributes attrs;
        try {
            attrs = Files.readAttributes(dir, BasicFileAttributes.class, LinkOption.NOFOLLOW_LINKS);
        } catch (NoSuchFileException e) {
            return;
        } catch (IOException e) {
            throw new ScenarioException(shown, "output folder cannot be read", e.getMessage());
        }
        if (attrs.isSymbolicLink()) {
            throw new ScenarioException(shown, "output folder is a symbolic link; flexarm replaces the folder, so give the folder itself");
        }
        if (!attrs.isDirectory()) {
            throw new ScenarioException(shown, "output folder exists and is not a folder");
        }
        try (DirectoryStream<Path> entries = Files.newDirectoryStream(dir)) {
            for (Path p : entries) {
                String name = p.getFileName().toString();
                if (!isOutputName(name) || !Files.isRegularFile(p, LinkOption.NOFOLLOW_LINKS)) {
                    throw new ScenarioException(shown, "output folder holds files that are not flexarm's outputs",
                            "'" + name + "'; flexarm replaces the whole folder, so give an empty or new one");
                }
            }
        } catch (IOException e) {
            throw new ScenarioException(shown, "output folder cannot be read", e.getMessage());
        }
    }

    /** Creates the temporary folder beside {@code dir} (and DIR's parent folders if missing). */
    static OutputFolder create(Path dir) throws IOException {
        return create(dir, OutputFolder::randomSuffix);
    }

    /** As {@link #create(Path)}, with the random suffixes drawn from {@code names} (for tests). */
    static OutputFolder create(Path dir, Supplier<String> names) throws IOException {
        OutputFolder f = new OutputFolder(dir, names);
        Files.createDirectories(f.parent);
        removeLeftovers(f.dir);
        OPEN.add(f);
        try {
            f.makeTemp();
        } catch (IOException | RuntimeException e) {
            f.close();
            throw e;
        }
        return f;
    }

    private void makeTemp() throws IOException {
        synchronized (lock) {
            for (int attempt = 0; attempt < 100; attempt++) {
                checkInterrupted();
                Path candidate = parent.resolve("." + dirName + ".tmp-" + PID + "-" + names.get());
                try {
                    Files.createDirectory(candidate); // mkdir: fails on anything there, link or not
                    temp = candidate;
                    return;
                } catch (FileAlreadyExistsException e) {
                    // taken (perhaps a planted link): draw another name
                }
            }
            throw new IOException("cannot create a temporary folder beside " + dir + ": every name tried is taken");
        }
    }

    /**
     * Removes the folders that runs killed by SIGKILL left beside {@code dir} (spec/CLI.md,
     * "Publishing output"): each entry named exactly {@code .DIRNAME.tmp-PID-RANDOM} or
     * {@code .DIRNAME.old-PID-RANDOM} that is a folder (not a link), owned by this user, holding
     * only flexarm's outputs, and whose PID is no running process. Never follows a link; anything
     * else is left alone; failures are ignored.
     *
     * @return the names removed
     */
    static List<String> removeLeftovers(Path dir) {
        Path d = dir.toAbsolutePath().normalize();
        List<String> removed = new ArrayList<>();
        if (d.getFileName() == null || d.getParent() == null) {
            return removed;
        }
        String prefix = "." + d.getFileName();
        Object me;
        List<Path> candidates = new ArrayList<>();
        try (DirectoryStream<Path> entries = Files.newDirectoryStream(d.getParent())) {
            for (Path p : entries) {
                String name = p.getFileName().toString();
                if (name.startsWith(prefix)) {
                    java.util.regex.Matcher m = LEFTOVER.matcher(name.substring(prefix.length()));
                    if (m.matches() && !processExists(m.group(1))) {
                        candidates.add(p);
                    }
                }
            }
            if (candidates.isEmpty()) {
                return removed;
            }
            me = ownUid();
        } catch (IOException | RuntimeException e) {
            return removed;
        }
        for (Path p : candidates) {
            try {
                BasicFileAttributes attrs = Files.readAttributes(p, BasicFileAttributes.class, LinkOption.NOFOLLOW_LINKS);
                if (!attrs.isDirectory() || attrs.isSymbolicLink()
                        || !Files.getAttribute(p, "unix:uid", LinkOption.NOFOLLOW_LINKS).equals(me)) {
                    continue;
                }
                List<Path> inside = new ArrayList<>();
                boolean onlyOutputs = true;
                try (DirectoryStream<Path> entries = Files.newDirectoryStream(p)) {
                    for (Path q : entries) {
                        if (isOutputName(q.getFileName().toString()) && Files.isRegularFile(q, LinkOption.NOFOLLOW_LINKS)) {
                            inside.add(q);
                        } else {
                            onlyOutputs = false;
                        }
                    }
                }
                if (!onlyOutputs || Files.isSymbolicLink(p)) {
                    continue;
                }
                for (Path q : inside) {
                    Files.deleteIfExists(q); // a regular file (a link would be unlinked itself, never followed)
                }
                Files.delete(p);
                removed.add(p.getFileName().toString());
            } catch (IOException | RuntimeException e) {
                // left as it is
            }
        }
        return removed;
    }

    /** Whether a process of that id runs; anything that is no usable process id counts as running. */
    private static boolean processExists(String digits) {
        if (digits.length() > 18) {
            return true;
        }
        long pid = Long.parseLong(digits);
        return pid <= 0 || ProcessHandle.of(pid).map(ProcessHandle::isAlive).orElse(false);
    }

    /** This process's (effective) user id: the owner of its /proc entry. */
    private static Object ownUid() throws IOException {
        return Files.getAttribute(Path.of("/proc/self/"), "unix:uid");
    }

    /** The temporary folder (for tests). */
    Path temporary() {
        return temp;
    }

    /** Warnings from the clean-up of the old folder (for the caller to print). */
    List<String> warnings() {
        return List.copyOf(warnings);
    }

    /** Writes a file of the temporary folder, created new (never through a link), synced and closed. */
    void write(String name, AtomicContent content) throws IOException {
        if (!isOutputName(name) || name.contains("/")) {
            throw new IllegalArgumentException("not an output file name: " + name);
        }
        FileChannel channel;
        synchronized (lock) {
            checkInterrupted();
            if (temp == null || published) {
                throw new IllegalStateException("no temporary folder to write into");
            }
            channel = FileChannel.open(temp.resolve(name), StandardOpenOption.CREATE_NEW, StandardOpenOption.WRITE,
                    LinkOption.NOFOLLOW_LINKS);
        }
        try (FileChannel ch = channel;
             Writer w = new BufferedWriter(new OutputStreamWriter(Channels.newOutputStream(ch), StandardCharsets.UTF_8),
                     1 << 16)) {
            content.writeTo(w);
            w.flush();
            ch.force(true);
        }
        checkInterrupted();
    }

    /** Writes text into a writer. */
    @FunctionalInterface
    interface AtomicContent {
        void writeTo(Writer writer) throws IOException;
    }

    /** Replaces DIR with the temporary folder; afterwards the old outputs are removed. */
    void publish() throws IOException {
        synchronized (lock) {
            checkInterrupted();
            IOException last = null;
            for (int attempt = 0; attempt < 1000 && !published; attempt++) {
                try {
                    Files.move(temp, dir, StandardCopyOption.ATOMIC_MOVE);
                    published = true;
                } catch (IOException e) {
                    last = e;
                    // DIR is taken (by the old run or a concurrent one): move it aside and retry.
                    Path aside = parent.resolve("." + dirName + ".old-" + PID + "-" + names.get());
                    try {
                        // One look at DIR: a concurrent run may replace it between two separate checks.
                        java.nio.file.attribute.BasicFileAttributes now = Files.readAttributes(dir,
                                java.nio.file.attribute.BasicFileAttributes.class, LinkOption.NOFOLLOW_LINKS);
                        if (!now.isDirectory()) {
                            throw new IOException(dir + " is no longer a folder; not replaced", e);
                        }
                        Files.move(dir, aside, StandardCopyOption.ATOMIC_MOVE);
                        oldFolders.add(aside);
                    } catch (NoSuchFileException gone) {
                        // a concurrent run moved it first
                    } catch (FileSystemException taken) {
                        // the name aside is taken (by a file, a link, a folder): the next attempt draws another
                        last = taken;
                    }
                }
            }
            if (!published) {
                throw new IOException("cannot publish " + dir, last);
            }
            temp = null;
            removeOldFolders();
        }
        OPEN.remove(this);
    }

    /** Removes the outputs in the folders moved aside; anything else is kept and reported. */
    private void removeOldFolders() {
        for (Path old : oldFolders) {
            try {
                try (DirectoryStream<Path> entries = Files.newDirectoryStream(old)) {
                    for (Path p : entries) {
                        if (isOutputName(p.getFileName().toString()) && Files.isRegularFile(p, LinkOption.NOFOLLOW_LINKS)) {
                            Files.delete(p);
                        }
                    }
                }
                Files.delete(old);
            } catch (IOException e) {
                warnings.add("kept " + old + " (the previous contents of " + dir + "): " + e.getMessage());
            }
        }
        oldFolders.clear();
    }

    /** Removes the temporary folder unless it was published. Never throws. */
    @Override
    public void close() {
        synchronized (lock) {
            if (!published && temp != null) {
                deleteTemp(temp);
                temp = null;
            }
            removeOldFolders();
        }
        OPEN.remove(this);
    }

    /** Deletes the temporary folder and the files in it (never following a link). */
    private static void deleteTemp(Path folder) {
        for (int pass = 0; pass < 3; pass++) {
            try (DirectoryStream<Path> entries = Files.newDirectoryStream(folder)) {
                for (Path p : entries) {
                    Files.deleteIfExists(p); // unlinks a link itself, never its target
                }
            } catch (NoSuchFileException e) {
                return;
            } catch (IOException e) {
                // retry below
            }
            try {
                Files.deleteIfExists(folder);
                return;
            } catch (IOException e) {
                // a file appeared meanwhile: another pass
            }
        }
    }

    private static void checkInterrupted() throws InterruptedIOException {
        if (interrupted) {
            throw new InterruptedIOException("interrupted by a signal");
        }
    }

    /** Whether a shutdown (SIGINT, SIGTERM) has begun. */
    static boolean isInterrupted() {
        return interrupted;
    }

    /** The shutdown hook: no new file or swap starts; every unpublished temporary folder is removed. */
    private static void interruptAll() {
        interrupted = true;
        for (OutputFolder f : OPEN) {
            f.close();
        }
    }
}
