package org.wisardq.brick;

/** A knowledge file that cannot be loaded or saved; the message names the file, the key and what was expected. */
public final class KnowledgeException extends Exception {
    private static final long serialVersionUID = 1L;

    public KnowledgeException(String message) {
        super(message);
    }
}
