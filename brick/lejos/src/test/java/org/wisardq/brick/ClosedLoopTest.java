package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.BufferedReader;
import java.io.File;
import java.io.IOException;
import java.io.InputStreamReader;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Arrays;
import java.util.List;
import java.util.Map;
import java.util.concurrent.TimeUnit;
import java.util.regex.Matcher;
import java.util.regex.Pattern;

import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.Timeout;
import org.junit.jupiter.api.io.TempDir;

/**
 * The closed loop, bit for bit (issue 7): the controller's --sim mode against {@code wisardq serve}
 * (ev3 robot, ev3-arena, 250 cycles) writes the same autowisard, qlearning and rng sections as
 * {@code wisardq run --robot ev3 --world ev3-arena} with the same seed.
 *
 * <p>Needs wisardq itself: runs when the system property {@code wisardq.bin} names the wisardq
 * executable ({@code make java-test} passes .venv/bin/wisardq when it exists), and is skipped
 * otherwise, so {@code mvn verify} works on a machine with Java alone.
 */
@Timeout(value = 600, unit = TimeUnit.SECONDS, threadMode = Timeout.ThreadMode.SEPARATE_THREAD)
class ClosedLoopTest {
    @TempDir
    Path tmp;

    private static String wisardq() {
        String bin = System.getProperty("wisardq.bin", "");
        Assumptions.assumeTrue(!bin.isEmpty() && new File(bin).canExecute(),
                "-Dwisardq.bin=/path/to/.venv/bin/wisardq not given: the closed loop against wisardq serve is skipped");
        return bin;
    }

    private static Map<String, Object> sections(Path knowledge) throws Exception {
        Map<String, Object> k = Vectors.obj(Json.parse(new String(Files.readAllBytes(knowledge), StandardCharsets.UTF_8)));
        k.keySet().retainAll(Arrays.asList("autowisard", "qlearning", "rng"));
        return k;
    }

    private void closedLoop(String bin, long seed, long serveSeed, boolean reset) throws Exception {
        closedLoop(bin, seed, serveSeed, reset, null);
    }

    /** With a token: the server is started with $WISARDQ_TOKEN and the controller given --token. */
    private void closedLoop(String bin, long seed, long serveSeed, boolean reset, String token) throws Exception {
        Path ref = tmp.resolve("run-" + seed);
        Process run = new ProcessBuilder(bin, "run", "--robot", "ev3", "--world", "ev3-arena", "--preset", "paper-ev3",
                "--cycles", "250", "--seed", Long.toUnsignedString(seed), "--out", ref.toString(), "--quiet")
                .redirectErrorStream(true).redirectOutput(tmp.resolve("run-" + seed + ".log").toFile()).start();
        assertTrue(run.waitFor(300, TimeUnit.SECONDS), "wisardq run finished");
        assertEquals(0, run.exitValue(), new String(Files.readAllBytes(tmp.resolve("run-" + seed + ".log")), StandardCharsets.UTF_8));

        ProcessBuilder pb = new ProcessBuilder(bin, "serve", "--robot", "ev3", "--world", "ev3-arena", "--seed",
                Long.toUnsignedString(serveSeed), "--port", "0").redirectErrorStream(true);
        pb.environment().remove(Main.TOKEN_ENV); // a token in this test's environment must not reach the server
        if (token != null) {
            pb.environment().put(Main.TOKEN_ENV, token);
        }
        Process serve = pb.start();
        final Process server = serve;
        Thread reaper = new Thread(server::destroyForcibly); // a test stopped by its timeout leaves no server behind
        Runtime.getRuntime().addShutdownHook(reaper);
        try {
            BufferedReader out = new BufferedReader(new InputStreamReader(serve.getInputStream(), StandardCharsets.UTF_8));
            // "listening on 127.0.0.1:PORT", printed once the socket is bound (warnings may come first)
            Matcher m = null;
            StringBuilder said = new StringBuilder();
            for (String line = out.readLine(); line != null && said.length() < 20000; line = out.readLine()) {
                said.append(line).append('\n');
                Matcher x = Pattern.compile("listening on (\\S+:\\d+)").matcher(line);
                if (x.find()) {
                    m = x;
                    break;
                }
            }
            assertTrue(m != null, "wisardq serve did not say where it listens: " + said);
            Path mine = tmp.resolve("java-" + seed + ".json");
            List<String> args = new java.util.ArrayList<String>(Arrays.asList("--sim", m.group(1), "--preset", "paper-ev3",
                    "--cycles", "250", "--seed", Long.toUnsignedString(seed), "--knowledge-out", mine.toString(), "--quiet"));
            if (reset) {
                args.add("--sim-reset");
            }
            if (token != null) {
                // first, clients that do not know the token: refused before the robot moves
                MainTest.Run wrong = MainTest.main("--sim", m.group(1), "--seed", "1", "--cycles", "5", "--token",
                        "not-the-right-token-0000", "--knowledge-out", tmp.resolve("wrong.json").toString());
                assertEquals(2, wrong.code, wrong.err);
                assertTrue(wrong.err.contains("refused the token (wrong token)") && !wrong.err.contains(token), wrong.err);
                MainTest.Run none = MainTest.main("--sim", m.group(1), "--seed", "1", "--cycles", "5", "--quiet",
                        "--knowledge-out", tmp.resolve("none.json").toString());
                assertEquals(1, none.code, none.err);
                assertTrue(none.err.contains("needs a token"), none.err);
                args.add("--token");
                args.add(token);
            }
            MainTest.Run r = MainTest.main(args.toArray(new String[0]));
            assertEquals(0, r.code, r.err);
            Vectors.assertSame(sections(ref.resolve("knowledge.json")), sections(mine), "seed " + seed);
        } finally {
            serve.destroy();
            serve.waitFor(10, TimeUnit.SECONDS);
            Runtime.getRuntime().removeShutdownHook(reaper);
        }
    }

    @Test
    void sameKnowledgeAsWisardqRunForSeveralSeeds() throws Exception {
        String bin = wisardq();
        for (long seed : new long[] {0, 7, 12345}) {
            closedLoop(bin, seed, seed, false);
        }
    }

    @Test
    void aServerWithATokenTakesTheHelloAndRefusesTheOthers() throws Exception {
        closedLoop(wisardq(), 7, 7, false, "closed-loop-token-" + System.nanoTime());
    }

    @Test
    void simResetPlacesTheServedRobotAsWisardqRunDoes() throws Exception {
        closedLoop(wisardq(), 42, 0, true); // served with seed 0, reset to 42 by the controller
    }

    private static String python(String bin, String script, Path dir) throws Exception {
        Path py = new File(bin).toPath().resolveSibling("python");
        Process p = new ProcessBuilder(py.toString(), "-c", script).directory(dir.toFile())
                .redirectError(dir.resolve("py.err").toFile()).start();
        BufferedReader r = new BufferedReader(new InputStreamReader(p.getInputStream(), StandardCharsets.UTF_8));
        StringBuilder sb = new StringBuilder();
        String line;
        while ((line = r.readLine()) != null) {
            sb.append(line).append('\n');
        }
        assertTrue(p.waitFor(120, TimeUnit.SECONDS));
        assertEquals(0, p.exitValue(), new String(Files.readAllBytes(dir.resolve("py.err")), StandardCharsets.UTF_8));
        return sb.toString();
    }

    /** A knowledge file written here loads in wisardq and in the ev3dev controller, and they read the same values. */
    @Test
    void javaKnowledgeLoadsInWisardqAndTheEv3devController() throws Exception {
        String bin = wisardq();
        for (String f : Vectors.agentVectors()) {
            Agent a = KnowledgeTest.replayed(new Replay(f));
            Path k = tmp.resolve("java-" + f);
            Knowledge.save(k, a);
            Object mine = Json.parse(Knowledge.dumps(a));
            String viaWisardq = python(bin, "import sys, json\nfrom wisardq import knowledge\n"
                    + "print(json.dumps(knowledge.to_dict(knowledge.load('" + k + "'))))", tmp);
            Vectors.assertSame(mine, Json.parse(viaWisardq.trim()), f + " read by wisardq");
            Path ev3dev = Vectors.dir().resolve("../brick/ev3dev").normalize();
            Assumptions.assumeTrue(Files.isRegularFile(ev3dev.resolve("wisardq_brick.py")), "brick/ev3dev not present");
            String viaEv3dev = python(bin, "import sys, json\nsys.path.insert(0, '" + ev3dev + "')\nimport wisardq_brick as w\n"
                    + "print(json.dumps(w.to_dict(w.load('" + k + "'))))", tmp);
            Vectors.assertSame(mine, Json.parse(viaEv3dev.trim()), f + " read by the ev3dev controller");
        }
    }
}
