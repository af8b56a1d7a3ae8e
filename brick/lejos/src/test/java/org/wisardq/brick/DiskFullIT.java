package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.BufferedReader;
import java.io.File;
import java.io.IOException;
import java.io.InputStreamReader;
import java.io.OutputStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.LinkOption;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.Map;
import java.util.TreeSet;
import java.util.concurrent.TimeUnit;

import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/**
 * A knowledge file the disk refuses (issue 23): the jar, run as the brick runs it ({@code java -jar}, --sim against
 * a scripted world in this JVM), exits 74 (EX_IOERR) with one line naming the path and the reason, leaves an old
 * file at that path byte for byte as it was, and leaves no temp file behind.
 *
 * <p>The limits are real: {@code prlimit --fsize} (RLIMIT_FSIZE; HotSpot catches SIGXFSZ and ignores it, so the
 * write past the limit fails with EFBIG, "File too large", instead of killing the JVM), and, where this process may
 * mount (root on Linux), a tmpfs that is full (ENOSPC) or that is remounted read-only in the middle of the run (EROFS:
 * the folder was writable at the start, as an SD card the kernel remounts read-only after errors).
 */
class DiskFullIT {
    @TempDir
    Path tmp;

    static final int EXIT_DISK = 74;

    /** A wall 3 forward moves ahead; from act number {@code failAt} on every act is an error; {@code onAct} runs at act {@code hookAt}. */
    static FakeServer.Handler wall(final int failAt, final int hookAt, final Runnable onAct) {
        return new FakeServer.Handler() {
            int steps, acts;

            @Override
            public String reply(Map<String, Object> req, int index) {
                Object op = req.get("op");
                if ("sense".equals(op)) {
                    double d = 90.0 - 30.0 * steps;
                    return "{\"ok\": true, \"reading\": {\"distance_cm\": " + (d > 0 ? Json.number(d) : "null")
                            + ", \"touch_left\": " + (steps >= 3) + ", \"touch_right\": false}}";
                }
                if ("act".equals(op)) {
                    int n = acts++;
                    if (n == hookAt && onAct != null) {
                        onAct.run();
                    }
                    if (n >= failAt) {
                        return "{\"ok\": false, \"error\": \"robot fell off the table\"}";
                    }
                    boolean forward = Vectors.i(req.get("action")) == 0;
                    if (forward && steps < 3) {
                        steps++;
                        return "{\"ok\": true, \"hit\": false, \"moved_m\": 0.03}";
                    }
                    return "{\"ok\": true, \"hit\": " + forward + ", \"moved_m\": 0.0}";
                }
                return "{\"ok\": true}";
            }
        };
    }

    static FakeServer.Handler wall() {
        return wall(Integer.MAX_VALUE, -1, null);
    }

    static final class Result {
        int code;
        String out;
        String err;
    }


    /** The command: java -jar wisardq-brick.jar ARGS, under {@code prlimit --fsize=N} unless fileSize < 0. */
    static List<String> command(long fileSize, String... args) {
        List<String> cmd = new ArrayList<String>();
        if (fileSize >= 0) {
            cmd.addAll(Arrays.asList("prlimit", "--fsize=" + fileSize + ":" + fileSize, "--"));
        }
        cmd.addAll(Arrays.asList(Paths.get(System.getProperty("java.home"), "bin", "java").toString(), "-jar",
                JarIT.jar().toAbsolutePath().toString()));
        cmd.addAll(Arrays.asList(args));
        return cmd;
    }

    static String[] args(FakeServer server, Path out, int cycles) {
        return new String[] {"--sim", server.address(), "--preset", "paper-ev3", "--cycles", String.valueOf(cycles),
            "--seed", "3", "--knowledge-out", out.toString(), "--quiet"};
    }

    /** Runs the jar against {@code world} (stdout and stderr are pipes: the file-size limit is not theirs). */
    Result run(FakeServer.Handler world, Path out, int cycles, long fileSize) throws Exception {
        Result r = new Result();
        try (FakeServer server = new FakeServer(world)) {
            Process p = new ProcessBuilder(command(fileSize, args(server, out, cycles))).directory(tmp.toFile()).start();
            p.getOutputStream().close();
            r.out = new String(Streams.readAll(p.getInputStream()), StandardCharsets.UTF_8);
            r.err = new String(Streams.readAll(p.getErrorStream()), StandardCharsets.UTF_8);
            assertTrue(p.waitFor(120, TimeUnit.SECONDS), "the controller did not end");
            r.code = p.exitValue();
        }
        return r;
    }

    static void assumePrlimit() throws Exception {
        Assumptions.assumeTrue(System.getProperty("os.name").startsWith("Linux"), "RLIMIT_FSIZE via prlimit is Linux's");
        boolean found = false;
        for (String dir : System.getenv("PATH").split(File.pathSeparator)) {
            found |= Files.isExecutable(Paths.get(dir, "prlimit"));
        }
        Assumptions.assumeTrue(found, "no prlimit (util-linux) on the PATH");
    }

    /** Exit 74; one stderr line naming the path and the reason; the old file as it was (or none); no temp file. */
    static void assertRefused(Result r, Path out, String reason, byte[] old, String... rest) throws IOException {
        assertEquals(EXIT_DISK, r.code, r.err);
        assertFalse(r.err.contains("Exception") || r.err.contains("\tat "), r.err);
        String[] lines = r.err.trim().split("\n");
        assertEquals(1, lines.length, r.err);
        String line = lines[0];
        assertTrue(line.startsWith("wisardq-brick: error: "), line);
        assertTrue(line.contains("cannot write " + out + ": " + reason + "; "), line);
        TreeSet<String> want = new TreeSet<String>(Arrays.asList(rest));
        if (old == null) {
            assertTrue(line.endsWith("; nothing was written"), line);
            assertFalse(Files.exists(out, LinkOption.NOFOLLOW_LINKS));
        } else {
            assertTrue(line.endsWith("; the old " + out + " is unchanged"), line);
            assertArrayEquals(old, Files.readAllBytes(out));
            want.add(out.getFileName().toString());
        }
        TreeSet<String> have = new TreeSet<String>();
        for (File f : out.getParent().toFile().listFiles()) {
            have.add(f.getName());
        }
        assertEquals(want, have, "no temp file left behind");
        assertFalse(r.out.contains("knowledge saved"), r.out);
    }

    /** The knowledge of an earlier, shorter run: what is at --knowledge-out before the run. */
    byte[] oldKnowledge() throws Exception {
        Path old = tmp.resolve("earlier.json");
        Result r = run(wall(), old, 2, -1);
        assertEquals(0, r.code, r.err);
        byte[] b = Files.readAllBytes(old);
        Files.delete(old);
        return b;
    }

    // -- prlimit --fsize: EFBIG ---------------------------------------------------------------------------

    @Test
    void aFilePastTheSizeLimitExits74AndKeepsTheOldFile() throws Exception {
        assumePrlimit();
        byte[] old = oldKnowledge();
        Path reference = tmp.resolve("reference.json");
        Result whole = run(wall(), reference, 12, -1);
        assertEquals(0, whole.code, whole.err);
        long size = Files.size(reference);
        Files.delete(reference);
        for (long limit : new long[] {0, 1, 1024, size - 1}) {
            for (boolean hadOld : new boolean[] {true, false}) {
                Path folder = Files.createDirectory(tmp.resolve("robot-" + limit + "-" + hadOld));
                Path out = folder.resolve("learned.json");
                if (hadOld) {
                    Files.write(out, old);
                }
                Result r = run(wall(), out, 12, limit);
                assertRefused(r, out, "File too large", hadOld ? old : null);
            }
        }
        Path fits = Files.createDirectory(tmp.resolve("fits")).resolve("learned.json");
        Result r = run(wall(), fits, 12, size);
        assertEquals(0, r.code, r.err);
        assertEquals(size, Files.size(fits));
        assertEquals(1, fits.getParent().toFile().listFiles().length);
    }

    @Test
    void aRobotFailureThenARefusedSaveExits74OnOneLine() throws Exception {
        assumePrlimit();
        byte[] old = oldKnowledge();
        Path out = Files.createDirectory(tmp.resolve("robot")).resolve("learned.json");
        Files.write(out, old);
        Result r = run(wall(8, -1, null), out, 100, 100);
        assertRefused(r, out, "File too large", old);
        assertTrue(r.err.contains("stopped after 8 cycles: ") && r.err.contains("robot fell off the table; cannot write "), r.err);
    }

    /** SIGTERM: the shutdown hook stops the motors and waits for the save; the disk refusing it makes the exit 74. */
    @Test
    void aSigtermThenARefusedSaveExits74() throws Exception {
        assumePrlimit();
        byte[] old = oldKnowledge();
        Path out = Files.createDirectory(tmp.resolve("robot")).resolve("learned.json");
        Files.write(out, old);
        Result r = new Result();
        try (FakeServer server = new FakeServer(wall())) {
            List<String> cmd = command(old.length / 2, args(server, out, 100000000));
            cmd.remove("--quiet");
            // the shell says its pid and execs prlimit, which execs java: the pid is the JVM's. (Process.destroy
            // would send the SIGTERM too, but it closes the pipes, and with them the line to be checked.)
            cmd.addAll(0, Arrays.asList("sh", "-c", "echo $$; exec \"$@\"", "sh"));
            Process p = new ProcessBuilder(cmd).directory(tmp.toFile()).start();
            try {
                BufferedReader lines = new BufferedReader(new InputStreamReader(p.getInputStream(), StandardCharsets.UTF_8));
                String pid = lines.readLine();
                for (int i = 0; i < 5; i++) {
                    String line = lines.readLine();
                    assertTrue(line != null && line.startsWith("cycle "), String.valueOf(line));
                }
                assertEquals(0, sh("kill", "-TERM", pid));
                StringBuilder rest = new StringBuilder();
                String line;
                while ((line = lines.readLine()) != null) {
                    rest.append(line).append('\n');
                }
                r.out = rest.toString();
                r.err = new String(Streams.readAll(p.getErrorStream()), StandardCharsets.UTF_8);
                assertTrue(p.waitFor(60, TimeUnit.SECONDS), "the controller did not end");
                r.code = p.exitValue();
            } finally {
                p.destroyForcibly();
            }
        }
        assertRefused(r, out, "File too large", old);
    }

    // -- a tmpfs of our own: ENOSPC, EROFS ----------------------------------------------------------------

    private static int sh(String... cmd) throws Exception {
        Process p = new ProcessBuilder(cmd).redirectErrorStream(true).start();
        p.getOutputStream().close();
        Streams.readAll(p.getInputStream());
        assertTrue(p.waitFor(60, TimeUnit.SECONDS));
        return p.exitValue();
    }

    /** Mounts a tmpfs of {@code size} bytes at {@code where}; skips the test where mounting is not permitted. */
    static void mountTmpfs(Path where, long size) throws Exception {
        Assumptions.assumeTrue(System.getProperty("os.name").startsWith("Linux"), "tmpfs mounts are Linux's");
        Files.createDirectory(where);
        Process p = new ProcessBuilder("mount", "-t", "tmpfs", "-o", "size=" + size + ",mode=0755", "wisardq-test", where.toString())
                .redirectErrorStream(true).start();
        String said = new String(Streams.readAll(p.getInputStream()), StandardCharsets.UTF_8).trim();
        assertTrue(p.waitFor(60, TimeUnit.SECONDS));
        Assumptions.assumeTrue(p.exitValue() == 0, "mounting a tmpfs is not permitted here: " + said);
    }

    static void unmount(Path where) throws Exception {
        if (sh("umount", where.toString()) != 0) {
            sh("umount", "-l", where.toString());
        }
    }

    /** Writes a file into {@code folder} until the file system has no room left. */
    static void fill(Path folder) throws IOException {
        try (OutputStream f = Files.newOutputStream(folder.resolve("filler"))) {
            byte[] page = new byte[4096];
            try {
                while (true) {
                    f.write(page);
                }
            } catch (IOException e) {
                assertEquals("No space left on device", e.getMessage());
            }
            try {
                while (true) {
                    f.write(0);
                }
            } catch (IOException e) {
                assertEquals("No space left on device", e.getMessage());
            }
        } catch (IOException e) {
            // closing a full file may fail once more; the file system is full either way
        }
    }

    @Test
    void aFullDiskExits74AndKeepsTheOldFile() throws Exception {
        byte[] old = oldKnowledge();
        for (boolean hadOld : new boolean[] {true, false}) {
            Path disk = tmp.resolve("disk-" + hadOld);
            mountTmpfs(disk, 64 * 1024);
            try {
                Path out = disk.resolve("learned.json");
                if (hadOld) {
                    Files.write(out, old);
                }
                fill(disk);
                Result r = run(wall(), out, 12, -1);
                assertRefused(r, out, "No space left on device", hadOld ? old : null, "filler");
            } finally {
                unmount(disk);
            }
        }
    }

    @Test
    void aFileSystemRemountedReadOnlyMidRunExits74AndKeepsTheOldFile() throws Exception {
        byte[] old = oldKnowledge();
        for (final boolean hadOld : new boolean[] {true, false}) {
            final Path sd = tmp.resolve("sd-" + hadOld);
            mountTmpfs(sd, 1024 * 1024);
            try {
                Path out = sd.resolve("learned.json");
                if (hadOld) {
                    Files.write(out, old);
                }
                final int[] remounted = {-1};
                Runnable readOnly = new Runnable() {
                    @Override
                    public void run() {
                        try {
                            remounted[0] = sh("mount", "-o", "remount,ro", sd.toString());
                        } catch (Exception e) {
                            throw new IllegalStateException(e);
                        }
                    }
                };
                Result r = run(wall(Integer.MAX_VALUE, 5, readOnly), out, 12, -1);
                Assumptions.assumeTrue(remounted[0] == 0, "remounting read-only is not permitted here");
                assertRefused(r, out, "Read-only file system", hadOld ? old : null);
            } finally {
                unmount(sd);
            }
        }
    }
}
