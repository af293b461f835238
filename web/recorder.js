// @ts-check
// Record: a WebM video of the canvas as drawn (the walker, its forces, the plots: what you see),
// with the browser's MediaRecorder. The app's Record command (toolbar, or window.biped.record)
// says whether a recording is wanted; this module follows it, reports what it is doing back to
// the app for the toolbar and the status line, and saves the file when the recording stops.
//
// Why here and not in Rust: MediaRecorder is the page's (canvas.captureStream, Blob, a download
// link); the app only holds the wish and shows the state, as it does for the CSV download.

/** Container and codecs in the order tried: VP9 is smaller; VP8 is everywhere. */
const TYPES = ['video/webm;codecs=vp9', 'video/webm;codecs=vp8', 'video/webm'];
const FPS = 30;
/** A chunk per second, so a stop loses at most a second and memory grows in steps. */
const TIMESLICE_MS = 1000;
/** The recording stops by itself past this size (memory stays bounded: ~10 min at 2 Mbit/s). */
export const MAX_BYTES = 256 << 20;

export class Recorder {
  /** @param {HTMLCanvasElement} canvas */
  constructor(canvas) {
    this.canvas = canvas;
    /** @type {MediaRecorder | null} */
    this.rec = null;
    /** @type {Blob[]} */
    this.chunks = [];
    this.bytes = 0;
    this.error = '';
    /** @type {((size: number) => void)[]} */
    this.waitingStop = [];
    this.name = 'biped.webm';
    /** Called when a recording ends: the file's size (0: none saved) and a problem ('' if none). @type {(size: number, error: string) => void} */
    this.onfinish = () => {};
  }

  /** The MIME type this browser records, or '' when it records none of ours. */
  static type() {
    if (typeof MediaRecorder !== 'function') return '';
    return TYPES.find((t) => MediaRecorder.isTypeSupported(t)) || '';
  }

  get active() {
    return this.rec !== null;
  }

  /** Starts recording; '' or why not. @param {string} name the file's name */
  start(name) {
    if (this.rec) return '';
    const type = Recorder.type();
    if (!type) return 'this browser cannot record WebM video (no MediaRecorder for video/webm)';
    if (typeof this.canvas.captureStream !== 'function') return 'this browser cannot capture the canvas (no captureStream)';
    try {
      const stream = this.canvas.captureStream(FPS);
      const rec = new MediaRecorder(stream, { mimeType: type, videoBitsPerSecond: 2_500_000 });
      this.chunks = [];
      this.bytes = 0;
      this.error = '';
      this.name = name || 'biped.webm';
      rec.ondataavailable = (e) => {
        if (e.data && e.data.size > 0) {
          this.chunks.push(e.data);
          this.bytes += e.data.size;
          if (this.bytes > MAX_BYTES && rec.state === 'recording') {
            this.error = `the recording reached ${Math.round(MAX_BYTES / 1048576)} MB and was stopped`;
            rec.stop();
          }
        }
      };
      rec.onerror = (e) => {
        this.error = `recording failed: ${/** @type {any} */ (e).error?.message || 'unknown error'}`;
      };
      rec.onstop = () => this.finish(type, stream);
      rec.start(TIMESLICE_MS);
      this.rec = rec;
      return '';
    } catch (e) {
      this.rec = null;
      return `recording could not start: ${e instanceof Error ? e.message : String(e)}`;
    }
  }

  /** Stops recording; the file is saved when the last chunk is in (finish). */
  stop() {
    if (this.rec && this.rec.state !== 'inactive') this.rec.stop();
  }

  /** @param {string} type @param {MediaStream} stream */
  finish(type, stream) {
    for (const t of stream.getTracks()) t.stop();
    this.rec = null;
    const blob = new Blob(this.chunks, { type: type.split(';')[0] });
    this.chunks = [];
    const size = blob.size;
    if (size > 0) {
      const url = URL.createObjectURL(blob);
      const a = document.createElement('a');
      a.href = url;
      a.download = this.name;
      document.body.appendChild(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 60_000);
    } else if (!this.error) {
      this.error = 'the recording is empty (no frame was drawn while it ran)';
    }
    this.onfinish(size, this.error);
    const waiting = this.waitingStop;
    this.waitingStop = [];
    for (const w of waiting) w(size);
  }

  /** A promise of the saved file's size, once the recording running now has stopped. */
  stopped() {
    if (!this.rec) return Promise.resolve(0);
    return new Promise((resolve) => this.waitingStop.push(resolve));
  }
}
