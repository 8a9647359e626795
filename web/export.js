// Export helpers: file names and downloads. The files themselves come from the
// core: the skeleton file as it is, and the rigged GLB (mesh, skin weights,
// joints) that the worker writes (worker.js, `bind`). Overlays are never exported.

/** `foo.obj` → `foo`; anything without an extension stays as it is. */
export function baseName(fileName) {
  const name = fileName.split(/[\\/]/).pop() || 'model';
  const dot = name.lastIndexOf('.');
  return dot > 0 ? name.slice(0, dot) : name;
}

export function download(data, fileName, type) {
  const blob = data instanceof Blob ? data : new Blob([data], { type });
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = fileName;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}
