package org.wisardq.brick;

import java.io.File;
import java.io.IOException;
import java.math.BigDecimal;
import java.math.BigInteger;
import java.nio.ByteBuffer;
import java.nio.channels.FileChannel;
import java.nio.charset.CharacterCodingException;
import java.nio.charset.CodingErrorAction;
import java.nio.charset.StandardCharsets;
import java.nio.file.AtomicMoveNotSupportedException;
import java.nio.file.FileSystemException;
import java.nio.file.Files;
import java.nio.file.NoSuchFileException;
import java.nio.file.Path;
import java.nio.file.StandardCopyOption;
import java.nio.file.StandardOpenOption;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.HashSet;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import java.util.Set;
import java.util.TreeSet;

/**
 * The knowledge file (format "wisardq-knowledge", version 1): the same JSON as src/wisardq/knowledge.py.
 *
 * <pre>
 * robot       "sonar13" | "ev3"
 * encoder     {kind, threshold}
 * autowisard  {config, mapping, classes, counts, cap_events}; classes[c] = [[ram, address, value], ...]
 * qlearning   {config, actions, rewards, table, last_spin[, steps]}; config[.epsilon_end, .epsilon_cycles]
 *             (optional, both or neither: the epsilon schedule; steps, its clock, exactly with it)
 * rng         {autowisard: "0x..", qlearning: "0x.."}
 * preset      (optional) the preset the agent was learned with, e.g. "paper-ev3"
 * settings    (optional) {"SECTION.FIELD": value}: the changes to that preset (wisardq run --set);
 *             reward, state_maker and learner are keys without a section
 * </pre>
 *
 * The controller does not use preset and settings; it checks their types, keeps them with the
 * agent ({@link Agent#origin()}) and writes them back, so they survive the trip to the brick.
 *
 * Reading validates every key (unknown, missing, wrong type, NaN/Infinity, shapes that do not fit
 * the config) and throws {@link KnowledgeException} naming the file and the key. Writing is atomic:
 * a temp file in the same folder, fsync, rename; when it fails, the old file is as it was and the
 * temp file is gone ({@link #isDiskError} tells a disk that refused it from other failures).
 */
public final class Knowledge {
    public static final String FORMAT = "wisardq-knowledge";
    public static final int VERSION = 1;
    public static final long MAX_FILE_BYTES = 64L * 1024 * 1024;
    /** The bounds of wisardq.knowledge: a RAM cell (uint32), class counts, cap events and steps (2^62). */
    public static final long MAX_COUNTER = 0xFFFFFFFFL;
    public static final long MAX_COUNT = 1L << 62;
    /** Q-values and rewards: finite and at most this large (wisardq.knowledge MAX_Q_VALUE, MAX_REWARD). */
    public static final double MAX_Q_VALUE = 1e12;
    public static final double MAX_REWARD = 1e6;
    private static final BigInteger U64_MAX = new BigInteger("18446744073709551615");

    private Knowledge() {}

    // -- writing --------------------------------------------------------------------------------

    static BigInteger unsigned(long v) {
        return new BigInteger(Unsigned.toString(v));
    }

    public static Map<String, Object> toJson(Agent agent) {
        AgentConfig cfg = agent.config();
        AutoWiSARD aw = agent.autowisard();
        QLearner q = agent.q();
        Map<String, Object> top = new LinkedHashMap<String, Object>();
        top.put("format", FORMAT);
        top.put("version", VERSION);
        top.put("robot", cfg.robot);
        Map<String, Object> enc = new LinkedHashMap<String, Object>();
        enc.put("kind", cfg.encoderKind());
        enc.put("threshold", cfg.threshold);
        top.put("encoder", enc);
        top.put("autowisard", autowisardJson(aw));
        top.put("qlearning", qlearningJson(agent));
        Map<String, Object> rng = new LinkedHashMap<String, Object>();
        rng.put("autowisard", SplitMix64.toHex(aw.rng().getState()));
        rng.put("qlearning", SplitMix64.toHex(q.rng().getState()));
        top.put("rng", rng);
        top.putAll(agent.origin());
        return top;
    }

    static Map<String, Object> autowisardConfigJson(AutoWiSARDConfig c) {
        Map<String, Object> m = new LinkedHashMap<String, Object>();
        m.put("input_bits", c.inputBits);
        m.put("tuple_size", c.tupleSize);
        m.put("w_min", c.wMin);
        m.put("w_max", c.wMax);
        m.put("theta", c.theta == null ? Json.NULL : c.theta);
        m.put("partial", c.partial);
        m.put("max_classes", c.maxClasses);
        m.put("seed", unsigned(c.seed));
        m.put("rams", c.rams());
        m.put("w_min_count", c.wMinCount());
        m.put("w_max_count", c.wMaxCount());
        return m;
    }

    static Map<String, Object> qConfigJson(QConfig c) {
        Map<String, Object> m = new LinkedHashMap<String, Object>();
        m.put("alpha", c.alpha);
        m.put("gamma", c.gamma);
        m.put("epsilon", c.epsilon);
        m.put("n_actions", c.nActions);
        m.put("max_states", c.maxStates);
        m.put("seed", unsigned(c.seed));
        if (c.scheduled()) { // only with a schedule: paper files stay as they were
            m.put("epsilon_end", c.epsilonEnd);
            m.put("epsilon_cycles", c.epsilonCycles);
        }
        return m;
    }

    static Map<String, Object> rewardsJson(RewardTable r) {
        Map<String, Object> m = new LinkedHashMap<String, Object>();
        m.put("hit", r.hit);
        m.put("forward", r.forward);
        m.put("spin_same", r.spinSame);
        m.put("spin_opposite", r.spinOpposite);
        return m;
    }

    private static Map<String, Object> autowisardJson(AutoWiSARD aw) {
        Map<String, Object> m = new LinkedHashMap<String, Object>();
        m.put("config", autowisardConfigJson(aw.config()));
        List<Object> mapping = new ArrayList<Object>();
        for (int[] row : aw.mapping()) {
            List<Object> r = new ArrayList<Object>();
            for (int v : row) {
                r.add(v);
            }
            mapping.add(r);
        }
        m.put("mapping", mapping);
        List<Object> classes = new ArrayList<Object>();
        List<Object> counts = new ArrayList<Object>();
        for (int c = 0; c < aw.classes(); c++) {
            List<Object> cells = new ArrayList<Object>();
            int[][] rams = aw.ramsOf(c);
            for (int j = 0; j < rams.length; j++) {
                for (int a = 0; a < rams[j].length; a++) {
                    if (rams[j][a] != 0) {
                        cells.add(Arrays.<Object>asList(j, a, rams[j][a] & 0xFFFFFFFFL));
                    }
                }
            }
            classes.add(cells);
            counts.add(aw.count(c));
        }
        m.put("classes", classes);
        m.put("counts", counts);
        m.put("cap_events", aw.capEvents());
        return m;
    }

    private static Map<String, Object> qlearningJson(Agent agent) {
        QLearner q = agent.q();
        Map<String, Object> m = new LinkedHashMap<String, Object>();
        m.put("config", qConfigJson(q.config()));
        m.put("actions", new ArrayList<Object>(Arrays.asList((Object[]) Actions.NAMES)));
        m.put("rewards", rewardsJson(agent.config().rewards));
        List<Object> table = new ArrayList<Object>();
        for (int s = 0; s < q.states(); s++) {
            List<Object> row = new ArrayList<Object>();
            for (double v : q.row(s)) {
                row.add(v);
            }
            table.add(row);
        }
        m.put("table", table);
        m.put("last_spin", agent.lastSpin());
        if (q.config().scheduled()) {
            m.put("steps", q.steps());
        }
        return m;
    }

    public static String dumps(Agent agent) {
        return Json.writePretty(toJson(agent)) + "\n";
    }

    /**
     * What the kernel says (strerror) when the disk refuses a write: ENOSPC, EFBIG (past {@code ulimit -f}: HotSpot
     * catches SIGXFSZ and ignores it, so the write fails instead of the JVM dying), EDQUOT (glibc's words, then
     * musl's) and EROFS. An IOException carries no errno, only these words (the C library's English ones: under a
     * translated LC_MESSAGES locale they would differ and the failure would be reported as any other, exit 1; the
     * brick runs in the C locale).
     */
    private static final String[] DISK_REASONS = {"No space left on device", "File too large", "Disk quota exceeded",
        "Quota exceeded", "Read-only file system"};

    /** The reason of a failed write, without the file NIO names before it (that may be the hidden temp file). */
    public static String reason(IOException e) {
        if (e instanceof FileSystemException && ((FileSystemException) e).getReason() != null) {
            return ((FileSystemException) e).getReason();
        }
        return e.getMessage() == null ? e.toString() : e.getMessage();
    }

    /** True when {@link #save} failed because the disk is full, the file too large, a quota exceeded or the file
     * system read-only. */
    public static boolean isDiskError(IOException e) {
        String why = reason(e);
        for (String r : DISK_REASONS) {
            if (r.equals(why)) {
                return true;
            }
        }
        return false;
    }

    public static void save(Path path, Agent agent) throws IOException {
        writeAtomic(path, dumps(agent));
    }

    /** Readers see the old file or the new one, never half of one. */
    public static void writeAtomic(Path path, String text) throws IOException {
        Path target = path.toAbsolutePath();
        Path dir = target.getParent();
        Path tmp = Files.createTempFile(dir, "." + target.getFileName() + ".", ".tmp");
        boolean done = false;
        try {
            try (FileChannel ch = FileChannel.open(tmp, StandardOpenOption.WRITE, StandardOpenOption.TRUNCATE_EXISTING)) {
                ByteBuffer buf = ByteBuffer.wrap(text.getBytes(StandardCharsets.UTF_8));
                while (buf.hasRemaining()) {
                    ch.write(buf);
                }
                ch.force(true);
            }
            // createTempFile makes 0600 files; give the file the permissions of an ordinary new file.
            File f = tmp.toFile();
            f.setReadable(true, false);
            try {
                Files.move(tmp, target, StandardCopyOption.ATOMIC_MOVE, StandardCopyOption.REPLACE_EXISTING);
            } catch (AtomicMoveNotSupportedException e) {
                Files.move(tmp, target, StandardCopyOption.REPLACE_EXISTING);
            }
            done = true;
        } finally {
            if (!done) {
                try {
                    Files.deleteIfExists(tmp);
                } catch (IOException e) {
                    // the write's own error is the one to report (this one would hide it)
                }
            }
        }
        try (FileChannel d = FileChannel.open(dir, StandardOpenOption.READ)) {
            d.force(true); // the rename itself reaches the disk (not possible everywhere: then skipped)
        } catch (IOException e) {
            // directories cannot be opened for fsync on some systems; the file data is already synced
        }
    }

    // -- reading --------------------------------------------------------------------------------

    public static Agent load(Path path) throws KnowledgeException {
        String src = path.toString();
        byte[] raw;
        try {
            if (Files.isDirectory(path)) {
                throw new KnowledgeException(src + ": is a directory, expected a knowledge file");
            }
            long size = Files.size(path);
            if (size > MAX_FILE_BYTES) {
                throw new KnowledgeException(src + ": " + size + " bytes is larger than the " + MAX_FILE_BYTES
                        + "-byte limit for knowledge");
            }
            raw = Files.readAllBytes(path);
        } catch (NoSuchFileException e) {
            throw new KnowledgeException(src + ": no such knowledge file");
        } catch (java.nio.file.AccessDeniedException e) {
            throw new KnowledgeException(src + ": permission denied");
        } catch (IOException e) {
            throw new KnowledgeException(src + ": cannot read (" + e + ")");
        }
        String text;
        try {
            text = StandardCharsets.UTF_8.newDecoder().onMalformedInput(CodingErrorAction.REPORT)
                    .onUnmappableCharacter(CodingErrorAction.REPORT).decode(ByteBuffer.wrap(raw)).toString();
        } catch (CharacterCodingException e) {
            throw new KnowledgeException(src + ": not UTF-8 text");
        }
        return parse(text, src);
    }

    public static Agent parse(String text, String source) throws KnowledgeException {
        Object data;
        try {
            data = Json.parse(text);
        } catch (Json.JsonException e) {
            throw new KnowledgeException(source + ": not valid JSON (" + e.getMessage() + ")");
        }
        return fromJson(data, source);
    }

    /** Typed accessors that fail with the source and the key path. */
    private static final class Checker {
        final String source;

        Checker(String source) {
            this.source = source;
        }

        KnowledgeException fail(String key, String expected, Object got) {
            String tail = got == null ? "" : ", got " + Json.describe(got);
            return new KnowledgeException(source + ": " + key + ": expected " + expected + tail);
        }

        @SuppressWarnings("unchecked")
        Map<String, Object> obj(Object d, String key, String... keys) throws KnowledgeException {
            if (!(d instanceof Map)) {
                throw fail(key, "an object", typeName(d));
            }
            Map<String, Object> m = (Map<String, Object>) d;
            Set<String> want = new TreeSet<String>(Arrays.asList(keys));
            Set<String> missing = new TreeSet<String>(want);
            missing.removeAll(m.keySet());
            if (!missing.isEmpty()) {
                throw fail(key, "the key(s) " + join(missing), null);
            }
            Set<String> unknown = new TreeSet<String>(m.keySet());
            unknown.removeAll(want);
            if (!unknown.isEmpty()) {
                throw fail(key, "only the keys " + join(want) + "; unknown: " + join(unknown), null);
            }
            return m;
        }

        long int_(Object v, String key, long lo, long hi) throws KnowledgeException {
            if (!(v instanceof BigInteger)) {
                throw fail(key, "an integer in [" + lo + ", " + hi + "]", v);
            }
            BigInteger b = (BigInteger) v;
            if (b.compareTo(BigInteger.valueOf(lo)) < 0 || b.compareTo(BigInteger.valueOf(hi)) > 0) {
                throw fail(key, "an integer in [" + lo + ", " + hi + "]", v);
            }
            return b.longValue();
        }

        long seed(Object v, String key) throws KnowledgeException {
            if (!(v instanceof BigInteger) || ((BigInteger) v).signum() < 0 || ((BigInteger) v).compareTo(U64_MAX) > 0) {
                throw fail(key, "an integer in [0, 18446744073709551615]", v);
            }
            return ((BigInteger) v).longValue(); // the low 64 bits: the unsigned value
        }

        double num(Object v, String key, double lo, double hi) throws KnowledgeException {
            String range = "[" + fmt(lo) + ", " + fmt(hi) + "]";
            double d;
            if (v instanceof Double) {
                d = (Double) v;
            } else if (v instanceof BigInteger) {
                d = ((BigInteger) v).doubleValue();
            } else {
                throw fail(key, "a finite number in " + range, v);
            }
            if (Double.isNaN(d) || Double.isInfinite(d) || d < lo || d > hi) {
                throw fail(key, "a finite number in " + range, v);
            }
            // 2^62 + 1 would load as 2^62: refuse, never round (as wisardq and the ev3dev reader do).
            if (v instanceof BigInteger && new BigDecimal(d).toBigIntegerExact().compareTo((BigInteger) v) != 0) {
                throw fail(key, "a number a double holds exactly", v);
            }
            return d;
        }

        List<Object> list(Object v, String key, int length) throws KnowledgeException {
            List<Object> l = list(v, key);
            if (l.size() != length) {
                throw fail(key, "a list of " + length + " items", l.size() + " items");
            }
            return l;
        }

        @SuppressWarnings("unchecked")
        List<Object> list(Object v, String key) throws KnowledgeException {
            if (!(v instanceof List)) {
                throw fail(key, "a list", typeName(v));
            }
            return (List<Object>) v;
        }

        List<Object> listMax(Object v, String key, long maxLen) throws KnowledgeException {
            List<Object> l = list(v, key);
            if (l.size() > maxLen) {
                throw fail(key, "at most " + maxLen + " items", l.size() + " items");
            }
            return l;
        }

        String str(Object v, String key, String... choices) throws KnowledgeException {
            if (v instanceof String && Arrays.asList(choices).contains(v)) {
                return (String) v;
            }
            throw fail(key, "one of " + join(Arrays.asList(choices)), v);
        }

        boolean bool(Object v, String key) throws KnowledgeException {
            if (!(v instanceof Boolean)) {
                throw fail(key, "true or false", v);
            }
            return (Boolean) v;
        }
    }

    private static String fmt(double d) {
        if (Double.isInfinite(d)) {
            return d > 0 ? "inf" : "-inf";
        }
        return d == Math.rint(d) ? new BigDecimal(d).toPlainString() : Double.toString(d);
    }

    private static String typeName(Object v) {
        if (v instanceof Map) {
            return "an object";
        }
        if (v instanceof List) {
            return "a list";
        }
        if (v instanceof String) {
            return "a string";
        }
        if (v instanceof Boolean) {
            return "a boolean";
        }
        if (v == Json.NULL) {
            return "null";
        }
        return "a number";
    }

    private static String join(Iterable<String> items) {
        StringBuilder sb = new StringBuilder();
        for (String s : items) {
            if (sb.length() > 0) {
                sb.append(", ");
            }
            sb.append(s);
        }
        return sb.toString();
    }

    public static Agent fromJson(Object data, String source) throws KnowledgeException {
        Checker ck = new Checker(source);
        refuseOtherPairings(data, source);
        List<String> topKeys = new ArrayList<String>(Arrays.asList("format", "version", "robot", "encoder",
                "autowisard", "qlearning", "rng"));
        for (String k : ORIGIN_KEYS) {
            if (data instanceof Map && ((Map<?, ?>) data).containsKey(k)) {
                topKeys.add(k);
            }
        }
        Map<String, Object> top = ck.obj(data, "(top level)", topKeys.toArray(new String[0]));
        Map<String, Object> origin = origin(ck, top);
        if (!FORMAT.equals(top.get("format"))) {
            throw ck.fail("format", Json.quote(FORMAT), top.get("format"));
        }
        if (!BigInteger.valueOf(VERSION).equals(top.get("version"))) {
            throw ck.fail("version", VERSION + " (this controller reads version " + VERSION + ")", top.get("version"));
        }
        String robot = ck.str(top.get("robot"), "robot", AgentConfig.SONAR13, AgentConfig.EV3);
        Map<String, Object> enc = ck.obj(top.get("encoder"), "encoder", "kind", "threshold");
        String kind = ck.str(enc.get("kind"), "encoder.kind", AgentConfig.SONAR13, AgentConfig.EV3);
        double threshold = ck.num(enc.get("threshold"), "encoder.threshold", 0, Double.POSITIVE_INFINITY);
        if (!kind.equals(robot)) {
            throw ck.fail("encoder.kind", Json.quote(robot) + " to match robot", kind);
        }
        if (!(threshold > 0)) {
            throw ck.fail("encoder.threshold", "a positive number", enc.get("threshold"));
        }

        Map<String, Object> awd = ck.obj(top.get("autowisard"), "autowisard", "config", "mapping", "classes", "counts",
                "cap_events");
        AutoWiSARDConfig awc = autowisardConfig(ck, awd.get("config"));
        if (awc.inputBits != Encoding.PATTERN_BITS) {
            throw ck.fail("autowisard.config.input_bits", Encoding.PATTERN_BITS + " for the " + robot + " encoder",
                    BigInteger.valueOf(awc.inputBits));
        }
        Map<String, Object> qd = ck.obj(top.get("qlearning"), "qlearning", present(top.get("qlearning"),
                new String[] {"config", "actions", "rewards", "table", "last_spin"}, "steps"));
        QConfig qc = qConfig(ck, qd.get("config"));
        if (qc.scheduled() != qd.containsKey("steps")) {
            throw ck.fail("qlearning.steps", "present exactly when qlearning.config has an epsilon schedule", null);
        }
        List<Object> actions = ck.list(qd.get("actions"), "qlearning.actions", qc.nActions);
        if (!actions.equals(Arrays.asList((Object[]) Actions.NAMES))) {
            throw ck.fail("qlearning.actions", "[\"forward\", \"spin_left\", \"spin_right\"]", actions);
        }
        Map<String, Object> rw = ck.obj(qd.get("rewards"), "qlearning.rewards", "hit", "forward", "spin_same",
                "spin_opposite");
        double rMax = MAX_REWARD;
        RewardTable rewards = new RewardTable(ck.num(rw.get("hit"), "qlearning.rewards.hit", -rMax, rMax),
                ck.num(rw.get("forward"), "qlearning.rewards.forward", -rMax, rMax),
                ck.num(rw.get("spin_same"), "qlearning.rewards.spin_same", -rMax, rMax),
                ck.num(rw.get("spin_opposite"), "qlearning.rewards.spin_opposite", -rMax, rMax));
        AgentConfig config;
        try {
            config = new AgentConfig(robot, threshold, awc, qc, rewards);
        } catch (IllegalArgumentException e) {
            throw new KnowledgeException(source + ": " + e.getMessage());
        }

        Agent agent = new Agent(config);
        AutoWiSARD aw = agent.autowisard();
        int[][] mapping = mapping(ck, awd.get("mapping"), awc);
        List<Object> classes = ck.listMax(awd.get("classes"), "autowisard.classes", awc.maxClasses);
        List<Object> counts = ck.list(awd.get("counts"), "autowisard.counts", classes.size());
        int cells = 1 << awc.tupleSize;
        List<int[][]> rams = new ArrayList<int[][]>();
        List<Long> classCounts = new ArrayList<Long>();
        for (int c = 0; c < classes.size(); c++) {
            String key = "autowisard.classes[" + c + "]";
            int[][] cls = aw.emptyClass();
            Set<Long> seen = new HashSet<Long>();
            List<Object> list = ck.listMax(classes.get(c), key, (long) awc.rams() * cells);
            for (int i = 0; i < list.size(); i++) {
                String ki = key + "[" + i + "]";
                List<Object> cell = ck.list(list.get(i), ki, 3);
                int j = (int) ck.int_(cell.get(0), ki + "[0] (ram)", 0, awc.rams() - 1);
                int a = (int) ck.int_(cell.get(1), ki + "[1] (address)", 0, cells - 1);
                long v = ck.int_(cell.get(2), ki + "[2] (value)", 1, MAX_COUNTER);
                if (!seen.add(((long) j << 32) | a)) {
                    throw ck.fail(ki, "each [ram, address] cell listed once", cell);
                }
                cls[j][a] = (int) v;
            }
            rams.add(cls);
            classCounts.add(ck.int_(counts.get(c), "autowisard.counts[" + c + "]", 1, MAX_COUNT));
        }
        long cap = ck.int_(awd.get("cap_events"), "autowisard.cap_events", 0, MAX_COUNT);

        List<Object> table = ck.list(qd.get("table"), "qlearning.table", classes.size());
        List<double[]> rows = new ArrayList<double[]>();
        for (int s = 0; s < table.size(); s++) {
            List<Object> row = ck.list(table.get(s), "qlearning.table[" + s + "]", qc.nActions);
            double[] r = new double[qc.nActions];
            for (int a = 0; a < r.length; a++) {
                r[a] = ck.num(row.get(a), "qlearning.table[" + s + "][" + a + "]", -MAX_Q_VALUE, MAX_Q_VALUE);
            }
            rows.add(r);
        }
        Object last = qd.get("last_spin");
        if (!(last instanceof BigInteger) || !(last.equals(BigInteger.valueOf(RewardTable.NO_SPIN))
                || last.equals(BigInteger.ONE) || last.equals(BigInteger.valueOf(2)))) {
            throw ck.fail("qlearning.last_spin", "-1 (none), 1 (left) or 2 (right)", last);
        }

        Map<String, Object> rng = ck.obj(top.get("rng"), "rng", "autowisard", "qlearning");
        long awState = hex(ck, rng.get("autowisard"), "rng.autowisard");
        long qState = hex(ck, rng.get("qlearning"), "rng.qlearning");

        aw.restore(mapping, rams, classCounts, cap, awState);
        long steps = qd.containsKey("steps") ? ck.int_(qd.get("steps"), "qlearning.steps", 0, MAX_STEPS) : 0;
        agent.q().restore(rows, qState, steps);
        agent.setLastSpin(((BigInteger) last).intValue());
        agent.origin().putAll(origin);
        return agent;
    }

    /**
     * Refuses, before it starts, a run of {@code cycles} that could write what the readers refuse
     * (wisardq's knowledge.check_room_to_run: the same rule and numbers). RAM cells, class counts and
     * cap events saturate ({@link AutoWiSARD}). Each cycle adds 1 to the steps. With gamma &lt; 1
     * Watkins' update never takes a value past M = max(the largest |Q| now, R / (1 - gamma)) for
     * rewards within R; only the roundings (at most 2^-50 of the value per update) creep past it.
     * With gamma = 1 each cycle may move a value by R.
     */
    public static void checkRoomToRun(Agent agent, long cycles, String source) throws KnowledgeException {
        QLearner q = agent.q();
        if (q.steps() > MAX_COUNT - cycles) {
            throw new KnowledgeException(source + ": qlearning.steps is at " + q.steps() + ", and " + cycles
                    + " cycles could take it past its limit " + MAX_COUNT + "; at most "
                    + Math.max(MAX_COUNT - q.steps(), 0) + " cycles");
        }
        double qNow = 0.0;
        for (int s = 0; s < q.states(); s++) {
            for (double v : q.row(s)) {
                qNow = Math.max(qNow, Math.abs(v));
            }
        }
        RewardTable r = agent.config().rewards;
        double reward = Math.max(Math.max(Math.abs(r.hit), Math.abs(r.forward)),
                Math.max(Math.abs(r.spinSame), Math.abs(r.spinOpposite)));
        double rounding = Math.pow(2.0, -50);
        double gamma = q.config().gamma;
        double worst;
        long room;
        if (gamma < 1.0) {
            double ceiling = Math.max(qNow, reward / (1.0 - gamma));
            worst = ceiling * (1.0 + cycles * rounding);
            room = worst > MAX_Q_VALUE ? Math.max((long) ((MAX_Q_VALUE / ceiling - 1.0) / rounding), 0) : cycles;
        } else {
            double perCycle = reward + MAX_Q_VALUE * rounding;
            worst = qNow + cycles * perCycle;
            room = Math.max((long) ((MAX_Q_VALUE - qNow) / perCycle), 0);
        }
        if (worst > MAX_Q_VALUE) {
            throw new KnowledgeException(source + ": the largest |Q-value| is " + qNow + " and rewards reach " + reward
                    + "; " + cycles + " cycles could take a Q-value past the limit 1e12; at most " + room + " cycles");
        }
    }

    /**
     * wisardq writes these keys only for pairings beyond the paper's (issue 16): {key, what this brick
     * runs instead}. The brick runs the paper's pairing alone, so it names the key, before the generic
     * unknown-key refusal (which is vaguer).
     */
    static final String[][] OTHER_PAIRINGS = {
        {"reward", "the reward table of Tables 2 and 5; learn it with wisardq run --reward table"},
        {"state_maker", "AutoWiSARD, the paper's state maker; learn it with wisardq run --set state_maker=autowisard"},
        {"learner", "one-step Q-learning, the paper's learner; learn it with wisardq run --set learner=q"},
    };

    private static void refuseOtherPairings(Object data, String source) throws KnowledgeException {
        if (!(data instanceof Map)) {
            return;
        }
        Map<?, ?> top = (Map<?, ?>) data;
        for (String[] pairing : OTHER_PAIRINGS) {
            if (top.containsKey(pairing[0])) {
                Object v = top.get(pairing[0]);
                throw new KnowledgeException(source + ": " + pairing[0] + ": "
                        + (v instanceof String ? Json.quote((String) v) : Json.describe(v))
                        + " is not run on this brick (it runs " + pairing[1] + ")");
            }
        }
    }

    /**
     * Optional top-level keys: what the agent was learned with (wisardq's preset and --set settings) and the
     * robot file it learned on (an EV3 robot file of Table 4, whose pattern the brick reads; one on the general
     * sensor model has robot "file", which the brick refuses).
     */
    static final String[] ORIGIN_KEYS = {"preset", "settings", "robot_file"};
    static final int MAX_SETTINGS = 1000;
    /** Settings keys without a section (wisardq run --reward, --set state_maker=..., --set learner=...). */
    static final List<String> SETTINGS_TOP_LEVEL = Arrays.asList("reward", "state_maker", "learner");

    @SuppressWarnings("unchecked")
    private static Map<String, Object> origin(Checker ck, Map<String, Object> top) throws KnowledgeException {
        Map<String, Object> out = new LinkedHashMap<String, Object>();
        if (top.containsKey("preset")) {
            Object p = top.get("preset");
            if (!(p instanceof String) || ((String) p).isEmpty() || ((String) p).length() > 100) {
                throw ck.fail("preset", "a preset name (a non-empty string)", p);
            }
            out.put("preset", p);
        }
        if (top.containsKey("settings")) {
            Object raw = top.get("settings");
            if (!(raw instanceof Map)) {
                throw ck.fail("settings", "an object of SECTION.FIELD: value", typeName(raw));
            }
            Map<String, Object> m = (Map<String, Object>) raw;
            if (m.size() > MAX_SETTINGS) {
                throw ck.fail("settings", "at most " + MAX_SETTINGS + " keys", m.size() + " keys");
            }
            for (Map.Entry<String, Object> e : m.entrySet()) {
                String k = e.getKey();
                int dot = k.indexOf('.');
                if ((dot <= 0 || dot == k.length() - 1) && !SETTINGS_TOP_LEVEL.contains(k)) {
                    throw ck.fail("settings", "SECTION.FIELD keys such as qlearning.alpha", k);
                }
                Object v = e.getValue();
                boolean ok = v == Json.NULL || v instanceof Boolean || v instanceof String || v instanceof BigInteger
                        || (v instanceof Double && !((Double) v).isNaN() && !((Double) v).isInfinite());
                if (!ok) {
                    throw ck.fail("settings." + k, "null, true, false, a finite number or a string", v);
                }
            }
            out.put("settings", new LinkedHashMap<String, Object>(m));
        }
        if (top.containsKey("robot_file")) {
            Map<String, Object> rf = ck.obj(top.get("robot_file"), "robot_file", "name", "digest");
            Map<String, Object> kept = new LinkedHashMap<String, Object>();
            for (String key : new String[] {"name", "digest"}) {
                Object v = rf.get(key);
                if (!(v instanceof String) || ((String) v).isEmpty() || ((String) v).length() > 200) {
                    throw ck.fail("robot_file." + key, "a non-empty string", v);
                }
                kept.put(key, v);
            }
            out.put("robot_file", kept);
        }
        return out;
    }

    /**
     * An AgentConfig as written in conformance vectors ({@code config}: robot, encoder,
     * autowisard, qlearning, rewards), validated like a knowledge file.
     */
    public static AgentConfig agentConfig(Object d, String source) throws KnowledgeException {
        Checker ck = new Checker(source);
        Map<String, Object> c = ck.obj(d, "config", "robot", "encoder", "autowisard", "qlearning", "rewards");
        String robot = ck.str(c.get("robot"), "config.robot", AgentConfig.SONAR13, AgentConfig.EV3);
        Map<String, Object> enc = ck.obj(c.get("encoder"), "config.encoder", "kind", "threshold");
        String kind = ck.str(enc.get("kind"), "config.encoder.kind", AgentConfig.SONAR13, AgentConfig.EV3);
        if (!kind.equals(robot)) {
            throw ck.fail("config.encoder.kind", Json.quote(robot) + " to match robot", kind);
        }
        double threshold = ck.num(enc.get("threshold"), "config.encoder.threshold", 0, Double.POSITIVE_INFINITY);
        AutoWiSARDConfig awc = autowisardConfig(ck, c.get("autowisard"));
        QConfig qc = qConfig(ck, c.get("qlearning"));
        Map<String, Object> rw = ck.obj(c.get("rewards"), "config.rewards", "hit", "forward", "spin_same", "spin_opposite");
        double rMax = MAX_REWARD;
        RewardTable rewards = new RewardTable(ck.num(rw.get("hit"), "config.rewards.hit", -rMax, rMax),
                ck.num(rw.get("forward"), "config.rewards.forward", -rMax, rMax),
                ck.num(rw.get("spin_same"), "config.rewards.spin_same", -rMax, rMax),
                ck.num(rw.get("spin_opposite"), "config.rewards.spin_opposite", -rMax, rMax));
        try {
            return new AgentConfig(robot, threshold, awc, qc, rewards);
        } catch (IllegalArgumentException e) {
            throw new KnowledgeException(source + ": " + e.getMessage());
        }
    }

    /** The AgentConfig as the vectors' {@code config} object (robot, encoder, autowisard, qlearning, rewards). */
    public static Map<String, Object> agentConfigJson(AgentConfig cfg) {
        Map<String, Object> m = new LinkedHashMap<String, Object>();
        m.put("robot", cfg.robot);
        Map<String, Object> enc = new LinkedHashMap<String, Object>();
        enc.put("kind", cfg.encoderKind());
        enc.put("threshold", cfg.threshold);
        m.put("encoder", enc);
        m.put("autowisard", autowisardConfigJson(cfg.autowisard));
        m.put("qlearning", qConfigJson(cfg.qlearning));
        m.put("rewards", rewardsJson(cfg.rewards));
        return m;
    }

    private static long hex(Checker ck, Object v, String key) throws KnowledgeException {
        if (!(v instanceof String)) {
            throw ck.fail(key, "a generator state like '0x0123456789abcdef'", v);
        }
        try {
            return SplitMix64.fromHex((String) v);
        } catch (IllegalArgumentException e) {
            throw new KnowledgeException(ck.source + ": " + key + ": " + e.getMessage());
        }
    }

    private static AutoWiSARDConfig autowisardConfig(Checker ck, Object d) throws KnowledgeException {
        String p = "autowisard.config";
        Map<String, Object> c = ck.obj(d, p, "input_bits", "tuple_size", "w_min", "w_max", "theta", "partial",
                "max_classes", "seed", "rams", "w_min_count", "w_max_count");
        boolean partial = ck.bool(c.get("partial"), p + ".partial");
        Object th = c.get("theta");
        Double theta = th == Json.NULL ? null : ck.num(th, p + ".theta", 0, Double.POSITIVE_INFINITY);
        AutoWiSARDConfig cfg;
        try {
            cfg = new AutoWiSARDConfig(
                    (int) ck.int_(c.get("input_bits"), p + ".input_bits", 1, 1 << 20),
                    (int) ck.int_(c.get("tuple_size"), p + ".tuple_size", 1, TupleMapping.MAX_TUPLE_SIZE),
                    ck.num(c.get("w_min"), p + ".w_min", 0, 1),
                    ck.num(c.get("w_max"), p + ".w_max", 0, 1),
                    theta, partial,
                    (int) ck.int_(c.get("max_classes"), p + ".max_classes", 1, 1 << 16),
                    ck.seed(c.get("seed"), p + ".seed"));
        } catch (IllegalArgumentException e) {
            throw ck.fail(p, "a valid AutoWiSARD configuration", e.getMessage());
        }
        long[] derived = {cfg.rams(), cfg.wMinCount(), cfg.wMaxCount()};
        String[] names = {"rams", "w_min_count", "w_max_count"};
        for (int k = 0; k < names.length; k++) {
            Object v = c.get(names[k]);
            if (!BigInteger.valueOf(derived[k]).equals(v)) {
                throw ck.fail(p + "." + names[k], derived[k] + " (derived from the config)", v);
            }
        }
        return cfg;
    }

    /** 2^62: the largest epsilon_cycles and steps a file may hold (as wisardq.knowledge). */
    static final long MAX_STEPS = MAX_COUNT;

    /** The required keys, and those of the optional ones that the object {@code d} has. */
    private static String[] present(Object d, String[] required, String... optional) {
        List<String> keys = new ArrayList<String>(Arrays.asList(required));
        for (String k : optional) {
            if (d instanceof Map && ((Map<?, ?>) d).containsKey(k)) {
                keys.add(k);
            }
        }
        return keys.toArray(new String[0]);
    }

    private static QConfig qConfig(Checker ck, Object d) throws KnowledgeException {
        String p = "qlearning.config";
        // epsilon_end and epsilon_cycles are optional (absent = the paper's constant epsilon)
        Map<String, Object> c = ck.obj(d, p, present(d, new String[] {"alpha", "gamma", "epsilon", "n_actions",
            "max_states", "seed"}, "epsilon_end", "epsilon_cycles"));
        if (c.containsKey("epsilon_end") != c.containsKey("epsilon_cycles")) {
            throw ck.fail(p, "both epsilon_end and epsilon_cycles, or neither", null);
        }
        int n = Actions.NAMES.length;
        double alpha = ck.num(c.get("alpha"), p + ".alpha", 0, 1);
        double gamma = ck.num(c.get("gamma"), p + ".gamma", 0, 1);
        double epsilon = ck.num(c.get("epsilon"), p + ".epsilon", 0, 1);
        int nActions = (int) ck.int_(c.get("n_actions"), p + ".n_actions", n, n);
        int maxStates = (int) ck.int_(c.get("max_states"), p + ".max_states", 1, 1 << 16);
        long seed = ck.seed(c.get("seed"), p + ".seed");
        Double end = null;
        long cycles = 0;
        if (c.containsKey("epsilon_end")) {
            end = ck.num(c.get("epsilon_end"), p + ".epsilon_end", 0, 1);
            cycles = ck.int_(c.get("epsilon_cycles"), p + ".epsilon_cycles", 1, MAX_STEPS);
        }
        return new QConfig(alpha, gamma, epsilon, nActions, maxStates, seed, end, cycles);
    }

    private static int[][] mapping(Checker ck, Object d, AutoWiSARDConfig cfg) throws KnowledgeException {
        List<Object> rows = ck.list(d, "autowisard.mapping", cfg.rams());
        int[][] out = new int[cfg.rams()][cfg.tupleSize];
        int[] flat = new int[cfg.rams() * cfg.tupleSize];
        for (int j = 0; j < rows.size(); j++) {
            List<Object> row = ck.list(rows.get(j), "autowisard.mapping[" + j + "]", cfg.tupleSize);
            for (int k = 0; k < row.size(); k++) {
                out[j][k] = (int) ck.int_(row.get(k), "autowisard.mapping[" + j + "][" + k + "]", 0, cfg.inputBits - 1);
                flat[j * cfg.tupleSize + k] = out[j][k];
            }
        }
        boolean[] seen = new boolean[cfg.inputBits];
        for (int i = 0; i < cfg.inputBits; i++) {
            if (seen[flat[i]]) {
                throw ck.fail("autowisard.mapping", "its first " + cfg.inputBits
                        + " positions to be a permutation of the input bits", null);
            }
            seen[flat[i]] = true;
        }
        return out;
    }
}
