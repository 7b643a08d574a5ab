// The page's one live connection (web/live.py, docs/web.md): a WebSocket carrying every task's list
// entry and console and the shown task's views, so that any number of running tasks leave the
// browser's other connections free for clicks. Reconnects after a drop (the server then sends
// everything again: `onOpen` lets the page forget what it was sent).
const RETRY_MS = 1000;

export class LiveStream {
  /** `onFrame(frame)` for each frame; `onOpen()` on each (re)connection; `onClose()` when it drops. */
  constructor({ onFrame, onOpen = () => {}, onClose = () => {} }) {
    Object.assign(this, { onFrame, onOpen, onClose, watching: { watch: null, next: 0 } });
    this.connect();
  }

  connect() {
    const scheme = window.location.protocol === 'https:' ? 'wss' : 'ws';
    this.socket = new WebSocket(`${scheme}://${window.location.host}/api/live`);
    this.socket.addEventListener('open', () => { this.onOpen(); this.send(); });
    this.socket.addEventListener('message', (e) => this.onFrame(JSON.parse(e.data)));
    this.socket.addEventListener('close', () => { this.onClose(); setTimeout(() => this.connect(), RETRY_MS); });
  }

  /** Show task `id`'s live views (null: none); `next`: how many of its states the page has. */
  watch(id, next = 0) {
    this.watching = { watch: id, next };
    this.send();
  }

  send() {
    if (this.socket.readyState === WebSocket.OPEN) this.socket.send(JSON.stringify(this.watching));
  }
}
