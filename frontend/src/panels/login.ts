import { errorMessage } from "../api/client";
import type { AppContext } from "../state/context";
import { el, field, Panel } from "../ui/dom";

/** The login form; on success it puts the session in the store. */
export function mountLogin(root: HTMLElement, { api, store }: AppContext): Panel {
  const user = el("input", { type: "text", autocomplete: "username", required: "" });
  const password = el("input", { type: "password", autocomplete: "current-password", required: "" });
  const userField = field("User name", user);
  const passwordField = field("Password", password);
  const submit = el("button", { type: "submit" }, "Log in");
  const form = el("form", { class: "card", "aria-label": "Log in" }, el("h2", {}, "Log in"), userField.row,
    passwordField.row, submit);
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    passwordField.error.textContent = "";
    submit.disabled = true;
    try {
      const session = await api.login(user.value, password.value);
      store.set({ session: { username: session.username, role: session.role } });
    } catch (e) {
      passwordField.error.textContent = errorMessage(e);
    } finally {
      submit.disabled = false;
    }
  });
  root.replaceChildren(form);
  user.focus();
  return { dispose: () => form.remove() };
}
