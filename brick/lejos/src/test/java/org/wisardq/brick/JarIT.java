package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.DataInputStream;
import java.io.File;
import java.io.IOException;
import java.io.InputStream;
import java.lang.reflect.InvocationTargetException;
import java.lang.reflect.Method;
import java.net.URL;
import java.net.URLClassLoader;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.Enumeration;
import java.util.List;
import java.util.Map;
import java.util.TreeSet;
import java.util.concurrent.TimeUnit;
import java.util.zip.ZipEntry;
import java.util.zip.ZipFile;

import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/**
 * The packaged jar (after maven-shade-plugin, so a failsafe test): Gson inside it, relocated, Java 7
 * bytecode like the controller, small, and the jar alone reads and writes knowledge as the classes do.
 */
class JarIT {
    @TempDir
    Path tmp;

    static final String SHADED = "org/wisardq/brick/shaded/gson/";

    static Path jar() {
        return Paths.get(System.getProperty("brick.jar", "target/wisardq-brick.jar"));
    }

    @Test
    void everyClassInTheJarIsJava7Bytecode() throws IOException {
        int ours = 0, gson = 0;
        try (ZipFile z = new ZipFile(jar().toFile())) {
            for (Enumeration<? extends ZipEntry> en = z.entries(); en.hasMoreElements();) {
                ZipEntry e = en.nextElement();
                if (!e.getName().endsWith(".class")) {
                    continue;
                }
                try (InputStream in = z.getInputStream(e); DataInputStream d = new DataInputStream(in)) {
                    assertEquals(0xCAFEBABE, d.readInt(), e.getName());
                    d.readUnsignedShort();
                    assertEquals(51, d.readUnsignedShort(), e.getName() + " must run on Java 7");
                }
                if (e.getName().startsWith(SHADED)) {
                    gson++;
                } else {
                    ours++;
                }
            }
        }
        assertTrue(ours > 20 && gson >= 10, ours + " controller classes, " + gson + " Gson classes");
    }

    @Test
    void gsonIsRelocatedAloneWithItsLicence() throws IOException {
        TreeSet<String> shaded = new TreeSet<String>();
        try (ZipFile z = new ZipFile(jar().toFile())) {
            for (Enumeration<? extends ZipEntry> en = z.entries(); en.hasMoreElements();) {
                String n = en.nextElement().getName();
                assertTrue(n.startsWith("org/") || n.startsWith("META-INF/") || n.equals("ev3-body.json"), n);
                assertFalse(n.startsWith("META-INF/versions/"), n + ": a Java 9 module descriptor has no place on the brick");
                if (n.startsWith(SHADED) && n.endsWith(".class")) {
                    shaded.add(n.substring(SHADED.length()));
                }
            }
            ZipEntry licence = z.getEntry("META-INF/LICENSE-gson.txt");
            assertTrue(licence != null, "Gson's licence travels with it");
            String text = new String(Streams.readAll(z.getInputStream(licence)), StandardCharsets.UTF_8);
            assertTrue(text.contains("Gson 2.11.0") && text.contains("Apache License") && text.contains("Version 2.0, January 2004"));
        }
        assertEquals(new TreeSet<String>(Arrays.asList("FormattingStyle.class", "Strictness.class",
                "internal/JsonReaderInternalAccess.class", "internal/TroubleshootingGuide.class", "stream/JsonReader$1.class",
                "stream/JsonReader.class", "stream/JsonScope.class", "stream/JsonToken.class", "stream/JsonWriter.class",
                "stream/MalformedJsonException.class", "stream/package-info.class")), shaded, "the streaming API alone");
        long size = Files.size(jar());
        assertTrue(size < 150000, "the jar stays small: " + size + " bytes (the streaming classes of Gson only)");
    }

    /** The shaded classes name nothing outside java.base (Java 8's compact1 profile, inside compact3) but one class left out. */
    @Test
    void theShadedGsonNeedsOnlyJavaBase() throws Exception {
        Path jdeps = Paths.get(System.getProperty("java.home"), "bin", "jdeps");
        Assumptions.assumeTrue(Files.isExecutable(jdeps), "no jdeps in " + System.getProperty("java.home"));
        Path dir = tmp.resolve("gson");
        try (ZipFile z = new ZipFile(jar().toFile())) {
            for (Enumeration<? extends ZipEntry> en = z.entries(); en.hasMoreElements();) {
                ZipEntry e = en.nextElement();
                if (e.getName().startsWith(SHADED) && e.getName().endsWith(".class")) {
                    Path f = dir.resolve(e.getName());
                    Files.createDirectories(f.getParent());
                    Files.write(f, Streams.readAll(z.getInputStream(e)));
                }
            }
        }
        Process p = new ProcessBuilder(jdeps.toString(), "-verbose:class", dir.toString()).redirectErrorStream(true).start();
        String out = new String(Streams.readAll(p.getInputStream()), StandardCharsets.UTF_8);
        assertTrue(p.waitFor(120, TimeUnit.SECONDS));
        assertEquals(0, p.exitValue(), out);
        List<String> missing = new ArrayList<String>();
        int edges = 0;
        for (String line : out.split("\n")) {
            java.util.regex.Matcher m = java.util.regex.Pattern.compile("^\\s+(\\S+)\\s+->\\s+(\\S+)\\s+(.+?)\\s*$").matcher(line);
            if (!m.matches()) {
                continue;
            }
            edges++;
            if (m.group(3).equals("not found")) {
                missing.add(m.group(1) + " -> " + m.group(2));
            } else {
                assertTrue(m.group(3).equals("java.base") || m.group(3).equals("gson"), line);
            }
        }
        assertTrue(edges > 30, out);
        // left out on purpose (pom.xml): only Gson's own Map adapter calls the hook that names it
        assertEquals(Arrays.asList("org.wisardq.brick.shaded.gson.stream.JsonReader$1 -> org.wisardq.brick.shaded.gson.internal.bind.JsonTreeReader"),
                missing, out);
    }

    /**
     * Every knowledge vector through the jar's classes (relocated Gson) gives what the compiled classes
     * with Gson beside them give: the same bytes written back, or the same message.
     */
    @Test
    void theJarReadsAndWritesKnowledgeAsTheClassesDo() throws Exception {
        Map<String, Object> vector = Vectors.load("knowledge-refusals.json");
        URL classes = Paths.get(System.getProperty("brick.classes.dir", "target/classes")).toUri().toURL();
        URL gson = com.google.gson.stream.JsonReader.class.getProtectionDomain().getCodeSource().getLocation();
        try (URLClassLoader jarOnly = new URLClassLoader(new URL[] {jar().toUri().toURL()}, null);
                URLClassLoader unshaded = new URLClassLoader(new URL[] {classes, gson}, null)) {
            assertTrue(jarOnly.loadClass("org.wisardq.brick.Json").getClassLoader() == jarOnly, "the jar's own Json");
            assertTrue(unshaded.loadClass("org.wisardq.brick.Json").getClassLoader() == unshaded, "the compiled Json");
            int n = 0;
            for (String list : new String[] {"cases", "accepted"}) {
                for (Object o : Vectors.list(vector.get(list))) {
                    Map<String, Object> c = Vectors.obj(o);
                    String name = c.get("name") + ".json", text = (String) c.get("text");
                    String mine = readAndWrite(jarOnly, text, name);
                    assertEquals(readAndWrite(unshaded, text, name), mine, name);
                    assertEquals(list.equals("cases"), mine.startsWith("refused: "), name + ": " + mine);
                    n++;
                }
            }
            assertTrue(n > 60, n + " files");
            // broken files, where the message comes from Gson's reader
            String text = (String) vector.get("valid");
            for (String bad : new String[] {text.replaceFirst("\"alpha\": ?[^,}]*", "\"alpha\": NaN"), text.substring(0, 100),
                text + "}", text.replaceFirst("\"alpha\"", "alpha")}) {
                String mine = readAndWrite(jarOnly, bad, "bad.json");
                assertEquals(readAndWrite(unshaded, bad, "bad.json"), mine);
                assertTrue(mine.startsWith("refused: bad.json: not valid JSON ("), mine);
            }
        }
    }

    /** Knowledge.dumps(Knowledge.parse(text, name)) with the classes of this loader, or "refused: " and the message. */
    private static String readAndWrite(ClassLoader loader, String text, String name) throws Exception {
        Class<?> k = loader.loadClass("org.wisardq.brick.Knowledge");
        Method dumps = k.getMethod("dumps", loader.loadClass("org.wisardq.brick.Agent"));
        try {
            return (String) dumps.invoke(null, k.getMethod("parse", String.class, String.class).invoke(null, text, name));
        } catch (InvocationTargetException e) {
            return "refused: " + e.getCause().getMessage();
        }
    }

    /** The jar alone, as the brick starts it (-jar; leJOS absent, --sim), with every class verified. */
    @Test
    void theJarRunsAloneAndWritesTheVectorsKnowledge() throws Exception {
        Replay r = new Replay("agent-paper-ev3-readings.json");
        Path out = tmp.resolve("k.json");
        try (FakeServer server = new FakeServer(FakeServer.replaying(r))) {
            List<String> cmd = new ArrayList<String>(Arrays.asList(Paths.get(System.getProperty("java.home"), "bin", "java").toString(),
                    "-Xverify:all", "-jar", jar().toString()));
            cmd.addAll(Arrays.asList(MainTest.simArgs(r, server, out)));
            cmd.add("--quiet");
            Process p = new ProcessBuilder(cmd).directory(tmp.toFile()).redirectErrorStream(true).start();
            String output = new String(Streams.readAll(p.getInputStream()), StandardCharsets.UTF_8);
            assertTrue(p.waitFor(60, TimeUnit.SECONDS));
            assertEquals(0, p.exitValue(), output);
            assertTrue(output.startsWith("done: "), output);
        }
        Vectors.assertSame(r.expected().get("knowledge"), Replay.sections(Knowledge.load(out)), "the jar's knowledge");
        assertEquals(Knowledge.dumps(Knowledge.load(out)), new String(Files.readAllBytes(out), StandardCharsets.UTF_8),
                "the same bytes as the classes write");

        Path bad = tmp.resolve("bad.json");
        Files.write(bad, "{\"format\": NaN}".getBytes(StandardCharsets.UTF_8));
        Process p = new ProcessBuilder(Paths.get(System.getProperty("java.home"), "bin", "java").toString(), "-Xverify:all", "-jar",
                jar().toString(), "--knowledge-in", bad.toString(), "--knowledge-out", tmp.resolve("o.json").toString())
                .redirectErrorStream(true).start();
        String output = new String(Streams.readAll(p.getInputStream()), StandardCharsets.UTF_8);
        assertTrue(p.waitFor(60, TimeUnit.SECONDS));
        assertEquals(2, p.exitValue(), output);
        assertEquals("wisardq-brick: error: " + bad + ": not valid JSON (NaN is not a number JSON allows at line 1 column 12 ($.format))",
                output.trim());
        assertFalse(new File(tmp.toFile(), "o.json").exists());
    }

}
