// Decoding of the base64 typed arrays in data.js (contract version 1).
//
// Every big array in data.js is the base64 of a little-endian typed array.
// atob() gives a binary string; we copy it into a fresh ArrayBuffer (so the
// typed-array view is always aligned) and view it with the wanted type.
// Browsers running this page are little-endian (all current ones are), so no
// byte swapping is done.

// Returns a Uint8Array with the bytes of the base64 string `b64`.
// `what` names the array in error messages. Throws Error on bad base64.
export function base64ToBytes(b64, what) {
  if (typeof b64 !== 'string') {
    throw new Error(`${what}: expected a base64 string, got ${typeof b64}`);
  }
  let bin;
  try {
    bin = atob(b64);
  } catch (e) {
    throw new Error(`${what}: invalid base64 (${e.message}); hint: data.js must ` +
                    'hold standard base64 with padding');
  }
  const bytes = new Uint8Array(new ArrayBuffer(bin.length));
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return bytes;
}

// Decodes `b64` as a typed array of `Type` (Float32Array, Uint32Array,
// Uint8Array) whose length must be a multiple of `group` elements.
// Returns null when `b64` is null/undefined/"". Throws Error naming `what`
// when the byte length does not fit the element size or the group.
export function decodeTyped(b64, Type, group, what) {
  if (b64 === null || b64 === undefined || b64 === '') return null;
  const bytes = base64ToBytes(b64, what);
  const size = Type.BYTES_PER_ELEMENT;
  if (bytes.byteLength % (size * group) !== 0) {
    throw new Error(`${what}: ${bytes.byteLength} bytes is not a multiple of ` +
                    `${size * group} (${group} x ${Type.name})`);
  }
  // bytes.buffer is a fresh ArrayBuffer starting at offset 0: aligned.
  return new Type(bytes.buffer, 0, bytes.byteLength / size);
}
