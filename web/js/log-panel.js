/** The log panel: server `log` messages, command errors and connection events, newest first. */

const MAX_ENTRIES = 200;

export class LogPanel {
  /** @param {HTMLOListElement} list */
  constructor(list) {
    this.list = list;
  }

  /**
   * @param {'info' | 'warn' | 'error'} level
   * @param {string} message
   * @param {string} [code] error code, shown in front of the message unless it already starts with it
   */
  add(level, message, code) {
    const li = document.createElement('li');
    li.className = level;
    const t = document.createElement('span');
    t.className = 't';
    t.textContent = new Date().toLocaleTimeString([], { hour12: false });
    li.append(t, withPrefix(code, message));
    this.list.prepend(li);
    while (this.list.childElementCount > MAX_ENTRIES) this.list.lastElementChild?.remove();
  }
}

/**
 * `prefix: message`, unless the message already starts with that prefix (server messages often
 * carry their own code or command name).
 * @param {string | undefined} prefix
 * @param {string} message
 */
export function withPrefix(prefix, message) {
  return prefix && !message.startsWith(`${prefix}: `) ? `${prefix}: ${message}` : message;
}
