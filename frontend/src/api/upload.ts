// Terrain uploads. fetch cannot report how much of a request body has been sent,
// so this module uses XMLHttpRequest for its `upload.onprogress`; everything else
// goes through client.ts.
import { Api, ApiError, TerrainOut } from "./client";

export interface TerrainUpload {
  name: string;
  dem: File;
  ortho?: File | null;
}

/** The server's `{error: {code, message, field}}` out of a refused request, whatever its body is. */
function refusal(xhr: XMLHttpRequest): ApiError {
  let e: { code?: string; message?: string; field?: string | null } = {};
  try {
    e = JSON.parse(xhr.responseText)?.error ?? {};
  } catch {
    // Not JSON (e.g. a proxy's HTML page): fall back to the status line below.
  }
  return new ApiError(xhr.status, e.code ?? "http_error", e.message ?? (xhr.statusText || `HTTP ${xhr.status}`),
    e.field ?? undefined);
}

/**
 * POST a DEM (and optional ortho) to /api/terrains as multipart form data.
 * `onProgress` gets the fraction of the request body sent so far, in [0, 1].
 */
export function uploadTerrain(api: Api, upload: TerrainUpload, onProgress: (fraction: number) => void): Promise<TerrainOut> {
  const form = new FormData();
  form.append("name", upload.name);
  form.append("dem", upload.dem, upload.dem.name);
  if (upload.ortho) form.append("ortho", upload.ortho, upload.ortho.name);

  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open("POST", "/api/terrains");
    // The session cookie authenticates this request, so it needs the same CSRF header as client.ts sends.
    const csrf = api.csrfToken;
    if (csrf) xhr.setRequestHeader("x-csrf-token", csrf);
    xhr.responseType = "text";
    // Upload listeners must be attached before send(), or the browser may not report progress at all.
    xhr.upload.onprogress = (event) => {
      if (event.lengthComputable && event.total > 0) onProgress(Math.min(1, event.loaded / event.total));
    };
    // Small bodies on a fast link can be sent without any progress event: "load" means all of it went.
    xhr.upload.onload = () => onProgress(1);
    xhr.onload = () => {
      if (xhr.status >= 200 && xhr.status < 300) {
        try {
          resolve(JSON.parse(xhr.responseText) as TerrainOut);
        } catch {
          reject(new ApiError(xhr.status, "bad_response", "the server's answer is not JSON"));
        }
      } else {
        reject(refusal(xhr));
      }
    };
    // A server that refuses an oversize body may close the connection mid-upload; the browser then
    // reports a network error, not the 413, so the message names both possibilities.
    xhr.onerror = () => reject(new ApiError(0, "network_error", "the upload failed: the server cannot be reached or refused a file that large"));
    xhr.onabort = () => reject(new ApiError(0, "aborted", "the upload was cancelled"));
    xhr.send(form);
  });
}
