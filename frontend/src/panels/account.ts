// The "Account" page (every user): change one's own password (the current one is required, and one's
// other browser sessions are closed), and one's API tokens: made with a name and an expiry, the
// secret shown once, listed by their first characters, revoked.
import { ApiError, errorMessage } from "../api/client";
import type { AppContext } from "../state/context";
import { el, field, Panel } from "../ui/dom";


export function mountAccount(root: HTMLElement, { api }: AppContext): Panel {
  const passwordCard = mountPasswordForm(api);
  const tokensCard = el("section", { class: "card", "aria-label": "API tokens" }, el("h2", {}, "API tokens"));
  root.replaceChildren(el("h2", { class: "page-title" }, "Account"), passwordCard, tokensCard);
  let alive = true;

  const list = el("ul", { class: "rows tokens", "aria-label": "Your tokens" });
  const name = el("input", { type: "text", maxlength: "100" });
  const days = el("input", { type: "number", min: "1", max: "3650", step: "1", placeholder: "never" });
  const nameField = field("Token name", name);
  const daysField = field("Expires in (days)", days);
  const create = el("button", { type: "submit" }, "Create token");
  const secret = el("input", { type: "text", readonly: "", "aria-label": "New token" });
  const shown = el("div", { class: "new-token", hidden: "" },
    el("p", {}, "Your new token, shown this once: copy it now (only its first characters are kept in the list)."), secret);
  const form = el("form", { "aria-label": "New token" }, nameField.row, daysField.row, create, shown);
  tokensCard.append(list, form);

  const refresh = async () => {
    const tokens = await api.myTokens();
    if (!alive) return;
    list.replaceChildren(...tokens.filter((t) => !t.revoked).map((t) => {
      const revoke = el("button", { type: "button", class: "secondary", "aria-label": `Revoke ${t.name || t.prefix || `token ${t.id}`}` },
        "Revoke");
      revoke.addEventListener("click", async () => {
        await api.revokeToken(t.id).catch(() => {});
        void refresh();
      });
      const expires = t.expires_at ? `expires ${t.expires_at.slice(0, 10)}` : "no expiry";
      return el("li", { class: "token" }, el("strong", {}, t.name || "(no name)"), ` ${t.prefix ? `${t.prefix}…` : ""} `,
        `made ${t.created_at.slice(0, 10)}, ${expires} `, revoke);
    }));
  };
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    nameField.error.textContent = daysField.error.textContent = "";
    const text = days.value.trim();
    try {
      const made = await api.createToken(name.value, text === "" ? null : Number(text));
      secret.value = made.token;
      shown.hidden = false;
      secret.select();
      name.value = days.value = "";
      await refresh();
    } catch (e) {
      (e instanceof ApiError && e.field === "expires_in_days" ? daysField : nameField).error.textContent = errorMessage(e);
    }
  });
  void refresh();
  return { dispose: () => { alive = false; root.replaceChildren(); } };
}

/** The change-password form: current, new and the new one again. */
function mountPasswordForm(api: AppContext["api"]): HTMLElement {
  const current = el("input", { type: "password", autocomplete: "current-password", required: "" });
  const next = el("input", { type: "password", autocomplete: "new-password", required: "", minlength: "10" });
  const again = el("input", { type: "password", autocomplete: "new-password", required: "" });
  const fields = { current: field("Current password", current), next: field("New password", next),
    again: field("New password again", again) };
  const status = el("p", { role: "status" });
  const form = el("form", { class: "card", "aria-label": "Change password" }, el("h2", {}, "Password"),
    fields.current.row, fields.next.row, fields.again.row, el("button", { type: "submit" }, "Change password"), status);
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    for (const f of Object.values(fields)) f.error.textContent = "";
    status.textContent = "";
    if (next.value !== again.value) {
      fields.again.error.textContent = "the two new passwords differ";
      return;
    }
    try {
      const done = await api.changePassword(current.value, next.value);
      current.value = next.value = again.value = "";
      status.textContent = `Password changed; ${done.sessions_closed} other session(s) closed.`;
    } catch (e) {
      const target = e instanceof ApiError && e.field === "current_password" ? fields.current : fields.next;
      target.error.textContent = errorMessage(e);
    }
  });
  return form;
}
