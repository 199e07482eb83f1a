// Getting files into the page: the open buttons, drag and drop, and the files named on
// `cpgmotion view`'s command line (listed by the server at files.json). Files over the
// size limit are refused before a byte is read.

/** Largest file the page reads, bytes (the server's limit too). */
export const SIZE_LIMIT = 64 * 1024 * 1024;

/** The one-line refusal of a file of `size` bytes, or null when it is within the limit. */
export function sizeRefusal(name, size) {
  if (size <= SIZE_LIMIT) return null;
  const mib = (size / 2 ** 20).toFixed(1);
  return `${name}: ${mib} MiB, over the viewer's limit of ${SIZE_LIMIT / 2 ** 20} MiB (not read)`;
}

/** Whether a file is a model file (JSON) rather than a clip (BVH), by its name. */
export function isModelFile(name) {
  return /\.json$/i.test(name);
}

/** Reads a File as text after checking its size; throws the refusal. */
export async function readFile(file) {
  const refusal = sizeRefusal(file.name, file.size);
  if (refusal) throw new Error(refusal);
  return file.text();
}

/**
 * Calls `onFile(file, role)` for files chosen with the `<input type=file>` elements
 * (`inputs`: role -> element) or dropped on `dropTarget` (role "main"; with shift held, "blend").
 */
export function bindFileInputs({ inputs, dropTarget, onFile }) {
  for (const [role, input] of Object.entries(inputs)) {
    input.addEventListener("change", () => {
      const [file] = input.files;
      input.value = ""; // choosing the same file again still fires change
      if (file) onFile(file, role);
    });
  }
  dropTarget.addEventListener("dragover", (event) => {
    event.preventDefault();
    dropTarget.classList.add("dropping");
  });
  dropTarget.addEventListener("dragleave", () => dropTarget.classList.remove("dropping"));
  dropTarget.addEventListener("drop", (event) => {
    event.preventDefault();
    dropTarget.classList.remove("dropping");
    const [file] = event.dataTransfer?.files ?? [];
    if (file) onFile(file, event.shiftKey ? "blend" : "main");
  });
}

/**
 * The files `cpgmotion view` was started with, as [{name, text}] (the first to open,
 * the second to blend with); [] when the page is not served by it.
 */
export async function commandLineFiles() {
  let listing;
  try {
    const response = await fetch("files.json", { cache: "no-store" });
    if (!response.ok) return [];
    listing = await response.json();
  } catch {
    return [];
  }
  const files = [];
  for (const { name, url, size } of listing.files ?? []) {
    const refusal = sizeRefusal(name, size);
    if (refusal) throw new Error(refusal);
    const response = await fetch(url, { cache: "no-store" });
    if (!response.ok) throw new Error(`${name}: the server answered ${response.status} ${response.statusText}`);
    files.push({ name, text: await response.text() });
  }
  return files;
}

/** Offers `text` as a file download called `name`. */
export function download(name, text, type = "text/plain") {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const link = Object.assign(document.createElement("a"), { href: url, download: name });
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}
