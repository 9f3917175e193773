/**
 * The VR view's address for a phone: when the bridge listens on a network address it answers
 * `/api/vr-link` with the view's URL(s), access token included, and a QR code (SVG) of the
 * first; on a loopback bind the answer has no URL and nothing is shown.
 */
import { tokenQuery } from './ws-client.js';

/**
 * Fills `box` with the QR code and URL, or leaves it hidden.
 * @param {HTMLElement} box
 * @returns {Promise<string | null>} the URL shown, or null
 */
export async function showVrLink(box) {
  let link;
  try {
    const res = await fetch(`/api/vr-link${tokenQuery()}`, { cache: 'no-store' });
    if (!res.ok) return null;
    link = await res.json();
  } catch {
    return null;
  }
  if (typeof link?.url !== 'string' || typeof link?.svg !== 'string') return null;
  const img = document.createElement('img');
  img.id = 'vr-qr';
  img.alt = `QR code of ${link.url}`;
  img.src = `data:image/svg+xml;charset=utf-8,${encodeURIComponent(link.svg)}`;
  const caption = document.createElement('div');
  caption.className = 'vr-link-url';
  caption.textContent = `On a phone: scan, then Fullscreen (F) and put it in the viewer — ${link.url}`;
  box.replaceChildren(img, caption);
  box.hidden = false;
  return link.url;
}
