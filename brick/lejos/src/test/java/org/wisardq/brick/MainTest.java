package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.ByteArrayOutputStream;
import java.io.File;
import java.io.IOException;
import java.io.InputStream;
import java.io.PrintStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.Collections;
import java.util.List;
import java.util.Map;
import java.util.concurrent.TimeUnit;

import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/** The command line: a whole --sim run against a scripted world, bad input (exit 2), failures (exit 1). */
class MainTest {
    @TempDir
    Path tmp;

    static final class Run {
        int code;
        String out;
        String err;
    }

    static Run main(String... args) {
        return mainWithEnv(Collections.<String, String>emptyMap(), args);
    }

    /**
     * A knowledge file the controller must refuse: written to {@code dir/NAME.json} and run for 3 cycles;
     * asserts exit code 2 and that no knowledge was written, and returns the run for its message.
     */
    static Run refusedAtLoad(Path dir, String name, String text) throws IOException {
        Path in = dir.resolve(name + ".json");
        Files.write(in, text.getBytes(StandardCharsets.UTF_8));
        Path out = dir.resolve(name + "-out.json");
        Run r = main("--knowledge-in", in.toString(), "--knowledge-out", out.toString(), "--cycles", "3");
        assertEquals(2, r.code, r.err);
        assertFalse(Files.exists(out), name + ": nothing written");
        return r;
    }

    static Run mainWithEnv(Map<String, String> env, String... args) {
        ByteArrayOutputStream o = new ByteArrayOutputStream(), e = new ByteArrayOutputStream();
        Run r = new Run();
        r.code = Main.run(args, env, new PrintStream(o, true), new PrintStream(e, true), false);
        r.out = new String(o.toByteArray(), StandardCharsets.UTF_8);
        r.err = new String(e.toByteArray(), StandardCharsets.UTF_8);
        return r;
    }

    static String[] simArgs(Replay r, FakeServer server, Path out) {
        return new String[] {"--sim", server.address(), "--preset", "paper-ev3", "--cycles", String.valueOf(r.cycles()),
            "--seed", Long.toUnsignedString(r.config.seed()), "--knowledge-out", out.toString()};
    }

    /**
     * The closed loop in miniature: the jar's --sim mode against a world that answers with the
     * readings and hits of agent-paper-ev3-readings.json writes exactly the vector's knowledge.
     */
    @Test
    void aSimRunOfThePaperEv3PresetWritesTheVectorsKnowledge() throws Exception {
        Replay r = new Replay("agent-paper-ev3-readings.json");
        Path out = tmp.resolve("k.json");
        Run run;
        try (FakeServer server = new FakeServer(FakeServer.replaying(r))) {
            run = main(simArgs(r, server, out));
            server.close();
            assertTrue(server.failure == null, String.valueOf(server.failure));
            assertEquals(2 * r.cycles() + 2, server.requests.size(), "sense, then act + sense per cycle, then close");
            assertEquals("{\"op\": \"close\"}", server.requests.get(server.requests.size() - 1));
        }
        assertEquals(0, run.code, run.err);
        assertEquals("", run.err);
        String[] lines = run.out.split("\n");
        assertEquals(r.cycles() + 1, lines.length, "one line per cycle and a summary");
        assertTrue(lines[0].startsWith("cycle 1 state 0 action "), lines[0]);
        assertTrue(lines[lines.length - 1].startsWith("done: " + r.cycles() + " cycles"), lines[lines.length - 1]);
        Agent saved = Knowledge.load(out);
        Vectors.assertSame(r.expected().get("knowledge"), Replay.sections(saved), "knowledge written by --sim");
    }

    @Test
    void continuingFromAKnowledgeFileRunsOnFromIt() throws Exception {
        Replay r = new Replay("agent-paper-ev3-readings.json");
        Path k1 = tmp.resolve("k1.json"), k2 = tmp.resolve("k2.json");
        try (FakeServer server = new FakeServer(FakeServer.replaying(r))) {
            Run a = main("--sim", server.address(), "--cycles", "40", "--seed", "2", "--knowledge-out", k1.toString(), "--quiet");
            assertEquals(0, a.code, a.err);
            assertEquals(1, a.out.split("\n").length, "--quiet prints the summary only");
        }
        try (FakeServer server = new FakeServer(FakeServer.replaying(r))) {
            Run b = main("--sim", server.address(), "--cycles", "40", "--knowledge-in", k1.toString(), "--preset", "paper-ev3",
                    "--knowledge-out", k2.toString(), "--quiet");
            assertEquals(0, b.code, b.err);
        }
        Agent first = Knowledge.load(k1), second = Knowledge.load(k2);
        assertTrue(second.autowisard().classes() >= first.autowisard().classes());
        assertFalse(SplitMix64.toHex(first.q().rng().getState()).equals(SplitMix64.toHex(second.q().rng().getState())),
                "the Q-learner drew on from its saved state");
        long drawn = 0;
        SplitMix64 g = new SplitMix64(first.q().rng().getState());
        while (g.getState() != second.q().rng().getState() && drawn < 1000) {
            g.nextU64();
            drawn++;
        }
        assertTrue(drawn >= 40 && drawn <= 80, "40 cycles draw 40 to 80 numbers from the saved state, drew " + drawn);
    }

    /** A fresh --preset nav-ev3 run is the scheduled preset: its decisions, its clock, its file. */
    @Test
    void aSimRunOfTheNavEv3PresetAnnealsAndWritesItsClock() throws Exception {
        Replay r = new Replay("agent-nav-ev3-readings.json");
        Path out = tmp.resolve("nav.json");
        try (FakeServer server = new FakeServer(FakeServer.replaying(r))) {
            Run run = main("--sim", server.address(), "--preset", "nav-ev3", "--cycles", "60", "--seed", "3",
                    "--knowledge-out", out.toString(), "--quiet");
            assertEquals(0, run.code, run.err);
        }
        Agent ref = new Agent(Presets.get(Presets.NAV_EV3, 3));
        ref.start(r.patterns.get(0));
        Replay.run(ref, r, 0, 60);
        Agent saved = Knowledge.load(out);
        assertEquals(60, saved.q().steps());
        assertTrue(saved.config().sameSettings(Presets.get(Presets.NAV_EV3, 3)));
        assertEquals(Knowledge.dumps(ref), new String(Files.readAllBytes(out), StandardCharsets.UTF_8));
    }

    private static void wisardq(Path log, String... args) throws Exception {
        List<String> cmd = new ArrayList<String>();
        cmd.add(System.getProperty("wisardq.bin"));
        cmd.addAll(Arrays.asList(args));
        Process p = new ProcessBuilder(cmd).redirectErrorStream(true).redirectOutput(log.toFile()).start();
        assertTrue(p.waitFor(300, TimeUnit.SECONDS), "wisardq " + args[0] + " finished");
        assertEquals(0, p.exitValue(), new String(Files.readAllBytes(log), StandardCharsets.UTF_8));
    }

    /**
     * A nav-ev3 file from `wisardq run --robot ev3 --preset nav-ev3` loads here, is written back byte for
     * byte, continues (its schedule's clock running on) and goes back to wisardq (needs -Dwisardq.bin).
     */
    @Test
    void aNavEv3FileFromWisardqRunContinuesHereAndGoesBack() throws Exception {
        String bin = System.getProperty("wisardq.bin", "");
        org.junit.jupiter.api.Assumptions.assumeTrue(!bin.isEmpty() && new File(bin).canExecute(),
                "-Dwisardq.bin not given: skipped");
        Path run1 = tmp.resolve("run1");
        wisardq(tmp.resolve("run1.log"), "run", "--robot", "ev3", "--preset", "nav-ev3", "--cycles", "60", "--seed", "5",
                "--out", run1.toString(), "--quiet");
        Path k1 = run1.resolve("knowledge.json");
        String text = new String(Files.readAllBytes(k1), StandardCharsets.UTF_8);
        Agent a = Knowledge.load(k1);
        assertEquals("nav-ev3", a.origin().get("preset"));
        assertEquals(60, a.q().steps());
        assertEquals(Presets.NAV_EV3_OBSTACLE_CM, a.config().threshold, 0.0); // what wisardq's nav-ev3 reads
        assertTrue(a.config().sameSettings(Presets.get(Presets.NAV_EV3, 5)), "wisardq's nav-ev3 is Presets.NAV_EV3");
        assertEquals(text, Knowledge.dumps(a));

        Path k2 = tmp.resolve("k2.json");
        try (FakeServer server = new FakeServer(FakeServer.replaying(new Replay("agent-nav-ev3-readings.json")))) {
            Run b = main("--sim", server.address(), "--cycles", "40", "--knowledge-in", k1.toString(), "--preset", "nav-ev3",
                    "--knowledge-out", k2.toString(), "--quiet");
            assertEquals(0, b.code, b.err);
        }
        Agent continued = Knowledge.load(k2);
        assertEquals(100, continued.q().steps());
        assertEquals("nav-ev3", continued.origin().get("preset"));

        Path run2 = tmp.resolve("run2");
        wisardq(tmp.resolve("run2.log"), "run", "--robot", "ev3", "--knowledge", k2.toString(), "--cycles", "10",
                "--out", run2.toString(), "--quiet");
        Map<String, Object> back = Vectors.obj(Json.parse(new String(Files.readAllBytes(run2.resolve("knowledge.json")),
                StandardCharsets.UTF_8)));
        assertEquals("nav-ev3", back.get("preset"));
        assertEquals(110, Vectors.i(Vectors.obj(back.get("qlearning")).get("steps")));
        assertEquals(10000, Vectors.i(Vectors.obj(Vectors.obj(back.get("qlearning")).get("config")).get("epsilon_cycles")));
    }

    @Test
    void badInputExitsTwoWithOneLine() throws IOException {
        Path out = tmp.resolve("k.json");
        Path bad = tmp.resolve("bad.json");
        Files.write(bad, "{\"format\": \"wisardq-knowledge\"}".getBytes(StandardCharsets.UTF_8));
        Replay sim = new Replay("agent-paper-sim.json");
        Path sonar = tmp.resolve("sonar.json");
        Files.write(sonar, Json.writePretty(KnowledgeTest.pythonKnowledge(sim)).getBytes(StandardCharsets.UTF_8));
        String o = out.toString();
        String[][] cases = {
            {"--bogus", "--knowledge-out", o}, {"unknown option --bogus"},
            {"--seed", "1"}, {"--knowledge-out"},
            {"--seed", "-1", "--knowledge-out", o}, {"--seed"},
            {"--seed", "18446744073709551616", "--knowledge-out", o}, {"--seed"},
            {"--knowledge-out", o}, {"--seed is required"},
            {"--seed", "1", "--cycles", "ten", "--knowledge-out", o}, {"--cycles"},
            {"--seed", "1", "--sim", "nohost", "--knowledge-out", o}, {"HOST:PORT"},
            {"--seed", "1", "--preset", "paper-nxt", "--knowledge-out", o}, {"unknown preset", "paper-ev3"},
            {"--seed", "1", "--preset", "paper-sim", "--knowledge-out", o}, {"sonar13", "ev3"},
            {"--knowledge-in", bad.toString(), "--knowledge-out", o}, {"bad.json", "(top level)"},
            {"--knowledge-in", tmp.resolve("none.json").toString(), "--knowledge-out", o}, {"no such knowledge file"},
            {"--knowledge-in", sonar.toString(), "--knowledge-out", o}, {"sonar13"},
            {"--seed", "1", "--knowledge-out", tmp.resolve("no/such/dir/k.json").toString()}, {"does not exist"},
            {"--seed", "1", "--knowledge-out", tmp.toString()}, {"folder"},
            {"--seed", "1", "--sim-reset", "--knowledge-out", o}, {"--sim-reset"},
            {"--seed", "1", "--token", "s3cret-token-0123456789", "--knowledge-out", o}, {"--token is for a served robot", "--sim"},
            {"--seed", "1", "--sim", "127.0.0.1:9", "--token"}, {"--token needs a value"},
            {"--seed", "1", "--wheel-mm", "0", "--knowledge-out", o}, {"--wheel-mm"},
            {"--seed", "1", "extra", "--knowledge-out", o}, {"unexpected argument"},
        };
        for (int k = 0; k < cases.length; k += 2) {
            Run r = main(cases[k]);
            String what = Arrays.toString(cases[k]) + " -> " + r.err;
            assertEquals(2, r.code, what);
            assertTrue(r.err.startsWith("wisardq-brick: error: ") && r.err.endsWith("\n")
                    && r.err.indexOf('\n') == r.err.length() - 1, "one line: " + what);
            for (String m : cases[k + 1]) {
                assertTrue(r.err.contains(m), what + " should mention " + m);
            }
            assertFalse(Files.exists(out), "nothing written on bad input: " + what);
        }
    }

    @Test
    void aContinuedFileRefusesAnotherPresetOrSeed() throws Exception {
        Replay r = new Replay("agent-paper-ev3-readings.json");
        Path k = tmp.resolve("k.json");
        Files.write(k, Json.writePretty(KnowledgeTest.pythonKnowledge(r)).getBytes(StandardCharsets.UTF_8));
        Run seed = main("--knowledge-in", k.toString(), "--seed", "99", "--knowledge-out", tmp.resolve("o.json").toString());
        assertEquals(2, seed.code);
        assertTrue(seed.err.contains("--seed 99 differs from the seed 2"), seed.err);
        Run help = main("--help");
        assertEquals(0, help.code);
        assertTrue(help.out.startsWith("usage: java -jar wisardq-brick.jar"), help.out);
    }

    @Test
    void aRobotFailureExitsOneAndStillSavesTheKnowledge() throws Exception {
        Path out = tmp.resolve("k.json");
        Run run;
        try (FakeServer server = new FakeServer((req, i) -> {
            if ("sense".equals(req.get("op"))) {
                return "{\"ok\": true, \"reading\": {\"distance_cm\": 50.0, \"touch_left\": false, \"touch_right\": false}}";
            }
            if ("act".equals(req.get("op"))) {
                return i < 10 ? "{\"ok\": true, \"hit\": false, \"moved_m\": 0.03}" : "{\"ok\": false, \"error\": \"robot fell off the table\"}";
            }
            return "{\"ok\": true}";
        })) {
            run = main("--sim", server.address(), "--seed", "5", "--cycles", "100", "--knowledge-out", out.toString(), "--quiet");
        }
        assertEquals(1, run.code);
        assertTrue(run.err.contains("robot fell off the table") && run.err.contains("stopped after 5 cycles"), run.err);
        assertTrue(Files.exists(out));
        assertEquals(1, Knowledge.load(out).autowisard().classes());
    }

    @Test
    void aTokenIsSentInAHelloFirstFromTheOptionOrTheEnvironment() throws Exception {
        String token = SimRobotTest.TOKEN;
        Map<String, String> otherEnv = Collections.singletonMap(Main.TOKEN_ENV, "the-environment-token-0123");
        for (int k = 0; k < 3; k++) {
            Path out = tmp.resolve("k" + k + ".json");
            Run run;
            FakeServer server = new FakeServer(SimRobotTest.withToken(k == 2 ? "the-environment-token-0123" : token));
            try {
                String[] base = {"--sim", server.address(), "--seed", "5", "--cycles", "3", "--knowledge-out", out.toString(),
                    "--quiet", "--sim-reset"};
                List<String> args = new ArrayList<String>(Arrays.asList(base));
                if (k < 2) {
                    args.add(k == 0 ? "--token" : "--token=" + token);
                    if (k == 0) {
                        args.add(token);
                    }
                }
                // --token wins over the environment; without it, $WISARDQ_TOKEN is used
                run = mainWithEnv(k == 1 ? otherEnv : k == 2 ? otherEnv : Collections.<String, String>emptyMap(),
                        args.toArray(new String[0]));
                server.close();
            } finally {
                server.close();
            }
            assertEquals(0, run.code, run.err);
            String sent = k == 2 ? "the-environment-token-0123" : token;
            assertEquals("{\"op\": \"hello\", \"token\": \"" + sent + "\"}", server.requests.get(0));
            assertEquals("{\"op\": \"reset\", \"seed\": 5}", server.requests.get(1));
            assertTrue(Files.exists(out));
            assertFalse(run.out.contains(sent) || run.err.contains(sent), "the token is never printed");
        }
    }

    @Test
    void aRefusedTokenIsBadInputOnOneLineAndNothingIsWritten() throws Exception {
        Path out = tmp.resolve("k.json");
        Run run;
        FakeServer server = new FakeServer(SimRobotTest.withToken(SimRobotTest.TOKEN));
        try {
            run = mainWithEnv(Collections.singletonMap(Main.TOKEN_ENV, "wrong-token-from-the-env"), "--sim", server.address(),
                    "--seed", "5", "--cycles", "3", "--knowledge-out", out.toString());
            server.close();
        } finally {
            server.close();
        }
        assertEquals(2, run.code, run.err);
        assertTrue(run.err.startsWith("wisardq-brick: error: --sim " + server.address() + ": the server refused the token (wrong token)")
                && run.err.indexOf('\n') == run.err.length() - 1, run.err);
        assertFalse(run.err.contains("wrong-token-from-the-env"), run.err);
        assertEquals(1, server.requests.size(), "only the hello: " + server.requests);
        assertFalse(Files.exists(out), "nothing written on a refused token");
    }

    @Test
    void withoutATokenNoHelloIsSentAndAnEmptyVariableCountsAsUnset() throws Exception {
        Replay r = new Replay("agent-paper-ev3-readings.json");
        Path out = tmp.resolve("k.json");
        Run run;
        try (FakeServer server = new FakeServer(FakeServer.replaying(r))) {
            run = mainWithEnv(Collections.singletonMap(Main.TOKEN_ENV, ""), simArgs(r, server, out));
            server.close();
            assertEquals(0, run.code, run.err);
            for (String req : server.requests) {
                assertFalse(req.contains("hello"), req);
            }
            assertEquals("{\"op\": \"sense\"}", server.requests.get(0));
        }
        Vectors.assertSame(r.expected().get("knowledge"), Replay.sections(Knowledge.load(out)), "knowledge written by --sim");
    }

    @Test
    void noServerExitsOne() throws IOException {
        int port;
        try (java.net.ServerSocket s = new java.net.ServerSocket(0)) {
            port = s.getLocalPort();
        }
        Run r = main("--sim", "127.0.0.1:" + port, "--seed", "1", "--knowledge-out", tmp.resolve("k.json").toString());
        assertEquals(1, r.code);
        assertTrue(r.err.contains("cannot connect"), r.err);
    }

    // -- in a JVM of its own, from the compiled classes alone (no leJOS, no JUnit) --------------------

    private static Process java(Path dir, String... args) throws IOException {
        String classes = System.getProperty("brick.classes.dir", "target/classes");
        List<String> cmd = new ArrayList<String>();
        cmd.add(Paths.get(System.getProperty("java.home"), "bin", "java").toString());
        cmd.add("-cp");
        cmd.add(classes + java.io.File.pathSeparator + gsonJar());
        cmd.add("org.wisardq.brick.Main");
        cmd.addAll(Arrays.asList(args));
        return new ProcessBuilder(cmd).directory(dir.toFile()).redirectErrorStream(false).start();
    }

    /** Gson, which the jar carries shaded (JarIT runs the jar itself); here the classes need it beside them. */
    static String gsonJar() {
        try {
            return Paths.get(com.google.gson.stream.JsonReader.class.getProtectionDomain().getCodeSource().getLocation().toURI())
                    .toString();
        } catch (java.net.URISyntaxException e) {
            throw new IllegalStateException(e);
        }
    }

    private static String read(InputStream in) throws IOException {
        ByteArrayOutputStream b = new ByteArrayOutputStream();
        byte[] buf = new byte[8192];
        int n;
        while ((n = in.read(buf)) > 0) {
            b.write(buf, 0, n);
        }
        return new String(b.toByteArray(), StandardCharsets.UTF_8);
    }

    @Test
    void theSimModeRunsWithoutLejosInItsOwnJvm() throws Exception {
        Replay r = new Replay("agent-paper-ev3-readings.json");
        Path out = tmp.resolve("k.json");
        try (FakeServer server = new FakeServer(FakeServer.replaying(r))) {
            List<String> args = new ArrayList<String>(Arrays.asList(simArgs(r, server, out)));
            args.add("--quiet");
            Process p = java(tmp, args.toArray(new String[0]));
            String stdout = read(p.getInputStream()), stderr = read(p.getErrorStream());
            assertTrue(p.waitFor(60, TimeUnit.SECONDS));
            assertEquals(0, p.exitValue(), stderr);
            assertTrue(stdout.startsWith("done: "), stdout);
        }
        Vectors.assertSame(r.expected().get("knowledge"), Replay.sections(Knowledge.load(out)), "child JVM knowledge");
    }

    @Test
    void hardwareModeWithoutLejosSaysSoAndExitsOne() throws Exception {
        Process p = java(tmp, "--seed", "1", "--cycles", "1", "--knowledge-out", tmp.resolve("k.json").toString());
        String stderr = read(p.getErrorStream());
        assertTrue(p.waitFor(60, TimeUnit.SECONDS));
        assertEquals(1, p.exitValue(), stderr);
        assertTrue(stderr.contains("leJOS classes are missing") && stderr.contains("--sim"), stderr);
        assertFalse(new File(tmp.toFile(), "k.json").exists());
    }

    @Test
    void badInputInItsOwnJvmExitsTwo() throws Exception {
        Process p = java(tmp, "--cycles", "-3", "--seed", "1", "--knowledge-out", "k.json");
        String stderr = read(p.getErrorStream());
        assertTrue(p.waitFor(60, TimeUnit.SECONDS));
        assertEquals(2, p.exitValue());
        assertEquals("wisardq-brick: error: --cycles expects an integer in [0, 100000000], got \"-3\"", stderr.trim());
    }

    /** Started without arguments (as the leJOS menu starts programs), it reads wisardq-brick.args beside itself. */
    @Test
    void withoutArgumentsItReadsTheArgsFileBesideIt() throws Exception {
        final Path src = Paths.get(System.getProperty("brick.classes.dir", "target/classes"));
        final Path copy = tmp.resolve("programs");
        Files.walkFileTree(src, new java.nio.file.SimpleFileVisitor<Path>() {
            @Override
            public java.nio.file.FileVisitResult preVisitDirectory(Path d, java.nio.file.attribute.BasicFileAttributes a)
                    throws IOException {
                Files.createDirectories(copy.resolve(src.relativize(d).toString()));
                return java.nio.file.FileVisitResult.CONTINUE;
            }

            @Override
            public java.nio.file.FileVisitResult visitFile(Path f, java.nio.file.attribute.BasicFileAttributes a) throws IOException {
                Files.copy(f, copy.resolve(src.relativize(f).toString()));
                return java.nio.file.FileVisitResult.CONTINUE;
            }
        });
        Replay r = new Replay("agent-paper-ev3-readings.json");
        Path out = tmp.resolve("menu.json");
        try (FakeServer server = new FakeServer(FakeServer.replaying(r))) {
            Files.write(copy.resolve(Main.ARGS_FILE), (String.join(" ", simArgs(r, server, out)) + " --quiet\n")
                    .getBytes(StandardCharsets.UTF_8));
            List<String> cmd = Arrays.asList(Paths.get(System.getProperty("java.home"), "bin", "java").toString(), "-cp",
                    copy.toString() + java.io.File.pathSeparator + gsonJar(), "org.wisardq.brick.Main");
            Process p = new ProcessBuilder(cmd).directory(tmp.toFile()).start();
            String stdout = read(p.getInputStream()), stderr = read(p.getErrorStream());
            assertTrue(p.waitFor(60, TimeUnit.SECONDS));
            assertEquals(0, p.exitValue(), stderr);
            assertTrue(stdout.startsWith("done: 250 cycles"), stdout);
        }
        Vectors.assertSame(r.expected().get("knowledge"), Replay.sections(Knowledge.load(out)), "menu start");
    }
}
