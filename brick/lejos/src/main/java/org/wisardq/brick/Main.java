package org.wisardq.brick;

import java.io.IOException;
import java.io.PrintStream;
import java.nio.file.Files;
import java.nio.file.LinkOption;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.Map;
import java.util.concurrent.CountDownLatch;
import java.util.concurrent.TimeUnit;

import org.wisardq.brick.ev3.EV3Hardware;

/**
 * The leJOS EV3 controller: AutoWiSARD + Q-learning on the brick (or on a robot served by
 * {@code wisardq serve} with --sim), saving what it learned as a wisardq knowledge file.
 *
 * <p>Exit codes (docs/lejos.md, the same as the ev3dev controller's): 0 done, 1 the robot or the
 * simulator failed, 2 bad input (including a token the --sim server refuses), 3 a hardware fault
 * (a port without its device at start, a stall that persists), 4 a low battery, 130 stopped with
 * ESCAPE; a signal ends the JVM with 128 + the signal (129 SIGHUP, 130 Ctrl-C, 143 SIGTERM) after
 * the shutdown hook stopped the motors and the knowledge was saved. After a start the knowledge
 * learned so far is saved on every one of them. 74 ({@link #EXIT_DISK}) instead, on any of them,
 * when the disk refused the knowledge file (full, the file past {@code ulimit -f}, a quota, a
 * read-only file system): one line says so, and an old file at that path is left as it was.
 */
public final class Main {
    static final String PROG = "wisardq-brick";
    /** sysexits EX_IOERR: the disk refused the knowledge file ({@link Knowledge#isDiskError}); the ev3dev controller
     * and wisardq's own command line exit 74 for the same errors. */
    static final int EXIT_DISK = 74;
    static final String USAGE = "usage: java -jar wisardq-brick.jar [--sim HOST:PORT [--sim-reset] [--token T]] [--preset paper-ev3|nav-ev3]\n"
            + "       [--cycles 250] (--seed S | --knowledge-in K.json) --knowledge-out K.json [--quiet]\n"
            + "       [--step-cm 3] [--spin-deg 45] [--wheel-mm 56] [--track-mm 120] [--speed 360] [--reverse-motors]\n"
            + "       [--min-battery-v 6.5] [--timeout-ms 30000]";

    /** Bad input: one line for the user, exit 2. */
    static final class UsageException extends Exception {
        private static final long serialVersionUID = 1L;

        UsageException(String message) {
            super(message);
        }
    }

    /** The environment variable --token falls back to (as for wisardq serve and the ev3dev controller). */
    static final String TOKEN_ENV = "WISARDQ_TOKEN";

    static final class Options {
        String sim;
        boolean simReset;
        /** --token as given (null when absent); see {@link #token(Options, Map)} for the one used. */
        String token;
        String preset;
        int cycles = 250;
        Long seed;
        Path knowledgeIn;
        Path knowledgeOut;
        boolean quiet;
        int timeoutMs = SimRobot.DEFAULT_TIMEOUT_MS;
        final DriveRobot.Geometry geometry = new DriveRobot.Geometry();
        boolean help;
    }

    private Main() {}

    /** Arguments for a start without any (the leJOS menu runs programs without arguments). */
    static final String ARGS_FILE = "wisardq-brick.args";

    public static void main(String[] args) {
        if (args.length == 0) {
            String[] fromFile = argsFile();
            if (fromFile != null) {
                args = fromFile;
            }
        }
        int code = run(args, System.out, System.err, true);
        if (!shuttingDown) {
            System.exit(code);
        }
    }

    private static volatile boolean shuttingDown;

    /** The words of wisardq-brick.args beside the jar, or null when there is no such file. */
    static String[] argsFile() {
        try {
            java.net.URL where = Main.class.getProtectionDomain().getCodeSource().getLocation();
            Path jar = Paths.get(where.toURI());
            Path file = (Files.isDirectory(jar) ? jar : jar.getParent()).resolve(ARGS_FILE);
            if (!Files.isRegularFile(file)) {
                return null;
            }
            String text = new String(Files.readAllBytes(file), java.nio.charset.StandardCharsets.UTF_8).trim();
            return text.isEmpty() ? new String[0] : text.split("\\s+");
        } catch (IOException | java.net.URISyntaxException | RuntimeException e) {
            return null;
        }
    }

    static Options parse(String[] args) throws UsageException {
        Options o = new Options();
        for (int i = 0; i < args.length; i++) {
            String a = args[i];
            if (a.equals("-h") || a.equals("--help")) {
                o.help = true;
                continue;
            }
            if (a.equals("--quiet")) {
                o.quiet = true;
                continue;
            }
            if (a.equals("--sim-reset")) {
                o.simReset = true;
                continue;
            }
            if (a.equals("--reverse-motors")) {
                o.geometry.motorSign = -1;
                continue;
            }
            String name = a, value;
            int eq = a.indexOf('=');
            if (a.startsWith("--") && eq > 0) {
                name = a.substring(0, eq);
                value = a.substring(eq + 1);
            } else {
                if (!a.startsWith("--")) {
                    throw new UsageException("unexpected argument " + Json.quote(a));
                }
                if (i + 1 >= args.length) {
                    throw new UsageException(a + " needs a value");
                }
                value = args[++i];
            }
            switch (name) {
                case "--sim":
                    SimRobot.parseAddress(value);
                    o.sim = value;
                    break;
                case "--token":
                    o.token = value;
                    break;
                case "--preset":
                    o.preset = value;
                    break;
                case "--cycles":
                    o.cycles = intArg(name, value, 0, 100000000);
                    break;
                case "--seed":
                    o.seed = seedArg(value);
                    break;
                case "--knowledge-in":
                    o.knowledgeIn = Paths.get(value);
                    break;
                case "--knowledge-out":
                    o.knowledgeOut = Paths.get(value);
                    break;
                case "--timeout-ms":
                    o.timeoutMs = intArg(name, value, 1, 3600000);
                    break;
                case "--step-cm":
                    o.geometry.stepCm = doubleArg(name, value);
                    break;
                case "--spin-deg":
                    o.geometry.spinDeg = doubleArg(name, value);
                    break;
                case "--wheel-mm":
                    o.geometry.wheelMm = doubleArg(name, value);
                    break;
                case "--track-mm":
                    o.geometry.trackMm = doubleArg(name, value);
                    break;
                case "--speed":
                    o.geometry.speedDegPerS = intArg(name, value, 1, 1000);
                    break;
                case "--min-battery-v":
                    o.geometry.minBatteryV = doubleArg(name, value);
                    break;
                default:
                    throw new UsageException("unknown option " + name);
            }
        }
        if (o.help) {
            return o;
        }
        if (o.knowledgeOut == null) {
            throw new UsageException("--knowledge-out K.json is required (where the learned knowledge is saved)");
        }
        if (o.token != null && o.sim == null) {
            throw new UsageException("--token is for a served robot (--sim HOST:PORT)");
        }
        if (o.simReset && (o.sim == null || o.seed == null)) {
            throw new UsageException("--sim-reset needs --sim and --seed");
        }
        if (o.knowledgeIn == null && o.seed == null) {
            throw new UsageException("--seed is required for a fresh run (or give --knowledge-in)");
        }
        try {
            o.geometry.validate();
        } catch (IllegalArgumentException e) {
            throw new UsageException(e.getMessage());
        }
        return o;
    }

    private static int intArg(String name, String v, int lo, int hi) throws UsageException {
        try {
            int n = Integer.parseInt(v);
            if (n >= lo && n <= hi) {
                return n;
            }
        } catch (NumberFormatException e) {
            // reported below
        }
        throw new UsageException(name + " expects an integer in [" + lo + ", " + hi + "], got " + Json.quote(v));
    }

    private static double doubleArg(String name, String v) throws UsageException {
        try {
            double d = Double.parseDouble(v);
            if (d > 0 && !Double.isInfinite(d)) {
                return d;
            }
        } catch (NumberFormatException e) {
            // reported below
        }
        throw new UsageException(name + " expects a positive number, got " + Json.quote(v));
    }

    static long seedArg(String v) throws UsageException {
        try {
            if (!v.isEmpty() && Character.isDigit(v.charAt(0))) {
                return Unsigned.parse(v, 10);
            }
        } catch (NumberFormatException e) {
            // reported below
        }
        throw new UsageException("--seed expects an integer in [0, 18446744073709551615], got " + Json.quote(v));
    }

    /** The agent to run: a fresh preset, or the knowledge file to continue (checked against --preset / --seed). */
    static Agent buildAgent(Options o) throws UsageException {
        if (o.knowledgeIn == null) {
            String name = o.preset == null ? Presets.PAPER_EV3 : o.preset;
            AgentConfig cfg;
            try {
                cfg = Presets.get(name, o.seed);
            } catch (IllegalArgumentException e) {
                throw new UsageException(e.getMessage());
            }
            checkEv3(cfg, "preset " + name);
            return new Agent(cfg);
        }
        Agent agent;
        try {
            agent = Knowledge.load(o.knowledgeIn);
        } catch (KnowledgeException e) {
            throw new UsageException(e.getMessage());
        }
        AgentConfig cfg = agent.config();
        checkEv3(cfg, o.knowledgeIn.toString());
        if (o.preset != null) {
            AgentConfig p;
            try {
                p = Presets.get(o.preset, cfg.seed());
            } catch (IllegalArgumentException e) {
                throw new UsageException(e.getMessage());
            }
            if (!p.sameSettings(cfg)) {
                throw new UsageException(o.knowledgeIn + " was not learned with preset " + o.preset
                        + " (its settings differ); leave --preset out to continue it with its own settings");
            }
        }
        if (o.seed != null && o.seed != cfg.seed() && !o.simReset) {
            throw new UsageException("--seed " + Unsigned.toString(o.seed) + " differs from the seed "
                    + Unsigned.toString(cfg.seed()) + " of " + o.knowledgeIn
                    + " (its generators continue from their saved states); leave --seed out");
        }
        return agent;
    }

    private static void checkEv3(AgentConfig cfg, String what) throws UsageException {
        if (!AgentConfig.EV3.equals(cfg.robot)) {
            throw new UsageException(what + " is for the " + cfg.robot + " robot; this controller drives an ev3 "
                    + "(Table 4: ultrasonic + two touch sensors): use --preset paper-ev3");
        }
    }

    private static void checkWritable(Path out) throws UsageException {
        Path dir = out.toAbsolutePath().getParent();
        if (dir == null || !Files.isDirectory(dir)) {
            throw new UsageException("--knowledge-out " + out + ": the folder " + dir + " does not exist");
        }
        if (!Files.isWritable(dir)) {
            throw new UsageException("--knowledge-out " + out + ": the folder " + dir + " is not writable");
        }
        if (Files.isDirectory(out)) {
            throw new UsageException("--knowledge-out " + out + " is a folder, expected a file name");
        }
    }

    /**
     * The token to send in the hello: --token, else $WISARDQ_TOKEN (an empty variable counts as
     * unset), else null (no hello: a server without a token needs none).
     */
    static String token(Options o, Map<String, String> env) {
        if (o.token != null) {
            return o.token;
        }
        String t = env.get(TOKEN_ENV);
        return t == null || t.isEmpty() ? null : t;
    }

    /** Runs the controller; returns the exit code. */
    static int run(String[] args, final PrintStream out, PrintStream err, boolean installHook) {
        return run(args, System.getenv(), out, err, installHook);
    }

    /** Runs the controller with {@code env} as its environment (for $WISARDQ_TOKEN); returns the exit code. */
    static int run(String[] args, Map<String, String> env, final PrintStream out, PrintStream err, boolean installHook) {
        Options o;
        Agent agent;
        try {
            o = parse(args);
            if (o.help) {
                out.println(USAGE);
                return 0;
            }
            checkWritable(o.knowledgeOut);
            agent = buildAgent(o);
            try { // nothing the run writes can pass a bound the readers refuse
                Knowledge.checkRoomToRun(agent, o.cycles, o.knowledgeIn == null ? "--cycles" : o.knowledgeIn.toString());
            } catch (KnowledgeException e) {
                throw new UsageException(e.getMessage());
            }
        } catch (UsageException e) {
            err.println(PROG + ": error: " + e.getMessage());
            return 2;
        } catch (IllegalArgumentException e) {
            err.println(PROG + ": error: " + e.getMessage());
            return 2;
        }

        final Robot robot;
        try {
            if (o.sim != null) {
                Object[] hp = SimRobot.parseAddress(o.sim);
                SimRobot sim = new SimRobot((String) hp[0], (Integer) hp[1], o.timeoutMs, token(o, env));
                if (o.simReset) {
                    try {
                        sim.reset(o.seed);
                    } catch (IOException e) {
                        sim.close();
                        throw e;
                    }
                }
                robot = sim;
            } else {
                robot = EV3Hardware.open(o.geometry);
            }
        } catch (SimRobot.TokenRefused e) {
            err.println(PROG + ": error: " + e.getMessage()); // a wrong or missing token: bad input
            return 2;
        } catch (HardwareFault e) {
            err.println(PROG + ": error: " + e.getMessage());
            return e.code;
        } catch (IOException | RuntimeException | LinkageError e) {
            String why = e instanceof NoClassDefFoundError
                    ? "the leJOS classes are missing (run this on the brick with jrun, or use --sim HOST:PORT): " + e.getMessage()
                    : e.getMessage();
            err.println(PROG + ": error: " + why);
            return 1;
        }

        final CountDownLatch saved = new CountDownLatch(1);
        final StopFlag stop = new StopFlag();
        Thread hook = null;
        if (installHook) {
            hook = new Thread(new Runnable() {
                @Override
                public void run() {
                    shuttingDown = true;
                    stop.set = true;
                    try {
                        robot.close(); // motors stop even when the JVM is killed with Ctrl-C / SIGTERM
                    } catch (IOException | RuntimeException e) {
                        // nothing more can be done while the JVM exits
                    }
                    try {
                        saved.await(5, TimeUnit.SECONDS); // let the main thread save the knowledge
                    } catch (InterruptedException e) {
                        Thread.currentThread().interrupt();
                    }
                }
            }, "wisardq-brick-stop");
            Runtime.getRuntime().addShutdownHook(hook);
        }

        int code = 0;
        int done = 0;
        final int total = o.cycles;
        final boolean quiet = o.quiet;
        Robot guarded = new StoppableRobot(robot, stop);
        String failure = null;
        final int[] hits = new int[1];
        final int[] completed = new int[1];
        try {
            done = agent.run(guarded, o.cycles, new Agent.Listener() {
                @Override
                public void onCycle(int i, Agent.Cycle c) {
                    completed[0] = i + 1;
                    if (c.hit) {
                        hits[0]++;
                    }
                    if (!quiet) {
                        out.println("cycle " + (i + 1) + " state " + c.state + " action " + Actions.NAMES[c.action]
                                + (c.hit ? " HIT" : "") + " reward " + c.reward + " -> state " + c.nextState + " ("
                                + c.event.jsonName + ")");
                    }
                }
            });
        } catch (IOException | RuntimeException e) {
            done = completed[0];
            if (!stop.set) {
                failure = e.getMessage() == null ? e.toString() : e.getMessage();
                code = e instanceof HardwareFault ? ((HardwareFault) e).code : 1;
            } // else: the shutdown hook closed the robot under a running cycle: a user stop, not a failure
        } finally {
            try {
                robot.close();
            } catch (IOException | RuntimeException e) {
                if (failure == null) {
                    failure = "closing the robot: " + e.getMessage();
                    code = 1;
                }
            }
        }
        try {
            Knowledge.save(o.knowledgeOut, agent);
        } catch (IOException e) {
            if (!Knowledge.isDiskError(e)) {
                err.println(PROG + ": error: cannot save the knowledge to " + o.knowledgeOut + ": " + e);
                saved.countDown();
                return 1;
            }
            // the write is atomic: what is at the path now is the old file, or nothing
            String then = Files.exists(o.knowledgeOut, LinkOption.NOFOLLOW_LINKS) ? "the old " + o.knowledgeOut + " is unchanged"
                    : "nothing was written";
            err.println(PROG + ": error: " + (failure == null ? "" : "stopped after " + done + " cycles: " + failure + "; ")
                    + "cannot write " + o.knowledgeOut + ": " + Knowledge.reason(e) + "; " + then);
            if (shuttingDown) {
                // a signal: the JVM would exit with 128 + the signal once the hook returns; the lost knowledge is the
                // news. The motors are stopped (the hook and the finally above), nothing else is left to do.
                err.flush();
                Runtime.getRuntime().halt(EXIT_DISK);
            }
            saved.countDown();
            return EXIT_DISK;
        }
        saved.countDown();
        if (failure != null) {
            err.println(PROG + ": error: stopped after " + done + " cycles: " + failure + " (knowledge so far saved to "
                    + o.knowledgeOut + ")");
        } else {
            if (done < total) {
                out.println("stopped by the user after " + done + " of " + total + " cycles");
                code = 130;
            }
            out.println("done: " + done + " cycles, " + hits[0] + " hits, " + agent.autowisard().classes()
                    + " states; knowledge saved to " + o.knowledgeOut);
        }
        if (hook != null && !shuttingDown) {
            try {
                Runtime.getRuntime().removeShutdownHook(hook);
            } catch (IllegalStateException e) {
                // already shutting down
            }
        }
        return code;
    }

    static final class StopFlag {
        volatile boolean set;
    }

    /** A robot whose stopRequested() also reports the shutdown hook's flag. */
    private static final class StoppableRobot implements Robot {
        private final Robot r;
        private final StopFlag flag;

        StoppableRobot(Robot r, StopFlag flag) {
            this.r = r;
            this.flag = flag;
        }

        @Override
        public EV3Reading sense() throws IOException {
            return r.sense();
        }

        @Override
        public Outcome act(int action) throws IOException {
            return r.act(action);
        }

        @Override
        public boolean stopRequested() {
            return flag.set || r.stopRequested();
        }

        @Override
        public void close() throws IOException {
            r.close();
        }
    }
}
