package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertTrue;
import static org.junit.jupiter.api.Assertions.fail;

import java.io.IOException;
import java.math.BigDecimal;
import java.math.BigInteger;
import java.nio.charset.StandardCharsets;
import java.nio.file.DirectoryStream;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.Collections;
import java.util.List;
import java.util.Map;
import java.util.TreeSet;

import org.junit.jupiter.api.DynamicTest;

/** Reads the conformance vectors (system property conformance.dir, set by the pom) and compares parsed JSON values. */
final class Vectors {
    private Vectors() {}

    static Path dir() {
        String d = System.getProperty("conformance.dir");
        Path p = d != null ? Paths.get(d) : Paths.get("../../conformance");
        assertTrue(Files.isDirectory(p), "conformance vectors not found at " + p.toAbsolutePath()
                + " (set -Dconformance.dir=...)");
        return p;
    }

    @SuppressWarnings("unchecked")
    static Map<String, Object> load(String name) {
        Path p = dir().resolve(name);
        try {
            return (Map<String, Object>) Json.parse(new String(Files.readAllBytes(p), StandardCharsets.UTF_8));
        } catch (IOException | Json.JsonException e) {
            throw new AssertionError("cannot read vector " + p + ": " + e, e);
        }
    }

    /** Every agent-*.json, sorted (new vectors are picked up without touching the tests). */
    static List<String> agentVectors() {
        List<String> names = new ArrayList<String>();
        try (DirectoryStream<Path> ds = Files.newDirectoryStream(dir(), "agent-*.json")) {
            for (Path p : ds) {
                names.add(p.getFileName().toString());
            }
        } catch (IOException e) {
            throw new AssertionError(e);
        }
        Collections.sort(names);
        return names;
    }

    /** A check of one refusal case: its name, its file's text and the key the message must name. */
    interface RefusalCheck {
        void check(String name, String text, String key) throws Exception;
    }

    /** One dynamic test per case of a refusal vector's {@code cases} list ({name, text, key} each). */
    static List<DynamicTest> perRefusal(Object cases, RefusalCheck check) {
        List<DynamicTest> tests = new ArrayList<DynamicTest>();
        for (Object o : list(cases)) {
            final Map<String, Object> c = obj(o);
            final String name = (String) c.get("name");
            tests.add(DynamicTest.dynamicTest(name, () -> check.check(name, (String) c.get("text"), (String) c.get("key"))));
        }
        return tests;
    }

    @SuppressWarnings("unchecked")
    static Map<String, Object> obj(Object v) {
        return (Map<String, Object>) v;
    }

    @SuppressWarnings("unchecked")
    static List<Object> list(Object v) {
        return (List<Object>) v;
    }

    static int i(Object v) {
        return ((BigInteger) v).intValueExact();
    }

    static long u64(Object v) {
        return ((BigInteger) v).longValue();
    }

    static double d(Object v) {
        return v instanceof BigInteger ? ((BigInteger) v).doubleValue() : (Double) v;
    }

    static long hex(Object v) {
        return SplitMix64.fromHex((String) v);
    }

    /** Parsed JSON values equal: integers exactly, doubles bit for bit, int vs float by exact value. */
    static String difference(Object expected, Object actual, String path) {
        if (expected instanceof Map && actual instanceof Map) {
            Map<String, Object> e = obj(expected), a = obj(actual);
            if (!e.keySet().equals(a.keySet())) {
                return path + ": keys " + new TreeSet<String>(e.keySet()) + " != " + new TreeSet<String>(a.keySet());
            }
            for (String k : new TreeSet<String>(e.keySet())) {
                String d = difference(e.get(k), a.get(k), path + "." + k);
                if (d != null) {
                    return d;
                }
            }
            return null;
        }
        if (expected instanceof List && actual instanceof List) {
            List<Object> e = list(expected), a = list(actual);
            if (e.size() != a.size()) {
                return path + ": " + e.size() + " items != " + a.size() + " items";
            }
            for (int k = 0; k < e.size(); k++) {
                String d = difference(e.get(k), a.get(k), path + "[" + k + "]");
                if (d != null) {
                    return d;
                }
            }
            return null;
        }
        if (expected instanceof Double && actual instanceof Double) {
            return Double.doubleToLongBits((Double) expected) == Double.doubleToLongBits((Double) actual) ? null
                    : path + ": " + expected + " != " + actual;
        }
        if ((expected instanceof Double || expected instanceof BigInteger)
                && (actual instanceof Double || actual instanceof BigInteger)) {
            BigDecimal e = expected instanceof Double ? new BigDecimal((Double) expected) : new BigDecimal((BigInteger) expected);
            BigDecimal a = actual instanceof Double ? new BigDecimal((Double) actual) : new BigDecimal((BigInteger) actual);
            return e.compareTo(a) == 0 ? null : path + ": " + expected + " != " + actual;
        }
        if (expected == null ? actual == null : expected.equals(actual)) {
            return null;
        }
        return path + ": " + Json.describe(expected) + " != " + Json.describe(actual);
    }

    static void assertSame(Object expected, Object actual, String what) {
        String d = difference(expected, actual, what);
        if (d != null) {
            fail("differs at " + d);
        }
    }

    /** A Java value written as JSON and parsed back, so it compares with a parsed vector. */
    static Object roundTrip(Object javaValue) {
        try {
            return Json.parse(Json.writePretty(javaValue));
        } catch (Json.JsonException e) {
            throw new AssertionError(e);
        }
    }
}
