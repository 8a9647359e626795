// The page side of the extraction worker (../worker.js): one module worker,
// one job at a time, the others queued. Cancelling a running job terminates the
// worker (wasm cannot be interrupted); the next job starts a fresh one.
//
//   const client = new WorkerClient();
//   const packed = await client.run({ type: 'obj', bytes, options }, { onProgress, signal });
//   client.dispose();   // terminates the worker, rejects what is left

/** Workers started and terminated by every client on the page (for tests). */
export const workerStats = { started: 0, terminated: 0 };

/** What an aborted job rejects with: the signal's reason, as `fetch` does. */
export function abortError(signal) {
  return signal?.reason ?? new DOMException('The extraction was aborted.', 'AbortError');
}

export class WorkerClient {
  #worker = null;
  #running = null;
  #queue = [];
  #nextId = 1;
  #disposed = false;

  /** True while a job runs or waits. */
  get busy() {
    return Boolean(this.#running) || this.#queue.length > 0;
  }

  /**
   * Run one job (see worker.js for the kinds). Resolves with the worker's packed
   * result; rejects with an Error carrying the core's message, or with an
   * AbortError when `signal` aborts or the client is cancelled.
   */
  run(job, { onProgress, signal } = {}) {
    return new Promise((resolve, reject) => {
      if (this.#disposed) {
        reject(new Error('the extractor has been disposed'));
        return;
      }
      if (signal?.aborted) {
        reject(abortError(signal));
        return;
      }
      const task = { job, onProgress, resolve, reject, signal, id: this.#nextId++ };
      if (signal) {
        task.onAbort = () => this.#abort(task, abortError(signal));
        signal.addEventListener('abort', task.onAbort, { once: true });
      }
      this.#queue.push(task);
      this.#pump();
    });
  }

  /** Abort the running job and every queued one. */
  cancel() {
    const error = () => new DOMException('The extraction was cancelled.', 'AbortError');
    for (const task of [...this.#queue]) this.#abort(task, error());
    if (this.#running) this.#abort(this.#running, error());
  }

  /** Cancel everything and terminate the worker; the client cannot be used again. */
  dispose() {
    this.cancel();
    this.#disposed = true;
    this.#terminate();
  }

  #abort(task, error) {
    if (this.#running === task) {
      this.#running = null;
      this.#terminate();
    } else {
      const at = this.#queue.indexOf(task);
      if (at < 0) return; // already settled
      this.#queue.splice(at, 1);
    }
    this.#settle(task);
    task.reject(error);
    this.#pump();
  }

  #settle(task) {
    task.signal?.removeEventListener('abort', task.onAbort);
  }

  #pump() {
    if (this.#running || this.#queue.length === 0 || this.#disposed) return;
    const task = this.#queue.shift();
    this.#running = task;
    this.#ensureWorker().postMessage({ ...task.job, id: task.id });
  }

  #ensureWorker() {
    if (this.#worker) return this.#worker;
    const worker = new Worker(new URL('../worker.js', import.meta.url), { type: 'module' });
    workerStats.started += 1;
    worker.onmessage = ({ data }) => {
      const task = this.#running;
      if (!task || data.id !== task.id) return;
      if (data.type === 'progress') {
        try {
          task.onProgress?.(data.stage);
        } catch (e) {
          // A throwing callback must not stop the extraction.
          queueMicrotask(() => { throw e; });
        }
        return;
      }
      this.#running = null;
      this.#settle(task);
      if (data.type === 'result') {
        task.resolve(data.result);
      } else {
        // After a trap the module is unusable: the next job gets a new worker.
        if (data.fatal) this.#terminate();
        task.reject(new Error(data.message));
      }
      this.#pump();
    };
    worker.onerror = (event) => {
      event.preventDefault();
      const task = this.#running;
      this.#running = null;
      this.#terminate();
      if (task) {
        this.#settle(task);
        task.reject(new Error(`the extractor stopped unexpectedly (${event.message || 'worker error'})`));
      }
      this.#pump();
    };
    this.#worker = worker;
    return worker;
  }

  #terminate() {
    if (!this.#worker) return;
    this.#worker.terminate();
    this.#worker = null;
    workerStats.terminated += 1;
  }
}
