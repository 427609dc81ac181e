// The "Admin" page (admins): the users (create; global role; disable; set a new password; issue an
// API token, shown once) and the members of a plan (their role on it, added and removed).
import { ApiError, errorMessage, type Schemas } from "../api/client";
import type { AppContext } from "../state/context";
import { el, field, Panel } from "../ui/dom";

const ROLES = ["viewer", "scientist", "planner", "admin"];
const PLAN_ROLES = ["viewer", "scientist", "planner"];

function select(options: string[], value: string, label: string): HTMLSelectElement {
  const s = el("select", { "aria-label": label }, ...options.map((o) => el("option", { value: o }, o)));
  s.value = value;
  return s;
}

/** Run ``work`` and tell its outcome in ``status``: ``done``, or what went wrong. True if it succeeded. */
async function reported(status: HTMLElement, work: () => Promise<unknown>, done: string): Promise<boolean> {
  status.textContent = "";
  try {
    await work();
    status.textContent = done;
    return true;
  } catch (e) {
    status.textContent = errorMessage(e);
    return false;
  }
}

export function mountAdmin(root: HTMLElement, ctx: AppContext): Panel {
  const users = mountUsers(ctx);
  const members = mountMembers(ctx);
  root.replaceChildren(el("h2", { class: "page-title" }, "Admin"), users.card, members.card);
  return { dispose: () => { users.dispose(); members.dispose(); root.replaceChildren(); } };
}

function mountUsers({ api }: AppContext): { card: HTMLElement; dispose(): void } {
  const status = el("p", { role: "status" });
  const rows = el("tbody", {});
  const table = el("table", { class: "users", "aria-label": "Users" },
    el("thead", {}, el("tr", {}, ...["User", "Role", "Disabled", "New password", "API token"].map((h) => el("th", {}, h)))), rows);
  const name = el("input", { type: "text", required: "", maxlength: "64" });
  const password = el("input", { type: "password", required: "", minlength: "10", autocomplete: "new-password" });
  const role = select(ROLES, "scientist", "Role of the new user");
  const f = { name: field("User name", name), password: field("Password", password) };
  const form = el("form", { "aria-label": "New user" }, el("h3", {}, "New user"), f.name.row, f.password.row,
    el("div", { class: "field" }, el("span", {}, "Role"), role), el("button", { type: "submit" }, "Create user"));
  const card = el("section", { class: "card", "aria-label": "Users" }, el("h2", {}, "Users"),
    el("div", { class: "table-scroll" }, table), status, form);
  let alive = true;

  const change = async (user: string, patch: Schemas["AccountChange"], done: string): Promise<boolean> => {
    const ok = await reported(status, () => api.changeUser(user, patch), done);
    await refresh();
    return ok;
  };
  // One row per account, kept across refreshes and updated in place: a password or token being
  // typed or shown in one row survives a change made in another.
  const shown = new Map<string, { tr: HTMLElement; update(a: Schemas["Account"]): void }>();
  const row = (a: Schemas["Account"]) => {
    const roleOf = select(ROLES, a.role, `Role of ${a.username}`);
    roleOf.addEventListener("change", () => void change(a.username, { role: roleOf.value as Schemas["Account"]["role"] },
      `${a.username} is now a ${roleOf.value}.`));
    const off = el("input", { type: "checkbox", "aria-label": `Disable ${a.username}` });
    off.checked = a.disabled;
    off.addEventListener("change", () => void change(a.username, { disabled: off.checked },
      `${a.username} is ${off.checked ? "disabled (their sessions are closed)" : "enabled again"}.`));
    const fresh = el("input", { type: "password", minlength: "10", autocomplete: "new-password",
      "aria-label": `New password for ${a.username}` });
    const set = el("button", { type: "button", class: "secondary" }, "Set");
    set.addEventListener("click", async () => {
      if (await change(a.username, { password: fresh.value }, `${a.username}'s password is set; their sessions are closed.`)) {
        fresh.value = "";
      }
    });
    const issue = el("button", { type: "button", class: "secondary", "aria-label": `Issue a token for ${a.username}` }, "Issue");
    const secret = el("input", { type: "text", readonly: "", hidden: "", "aria-label": `Token for ${a.username}` });
    issue.addEventListener("click", () => void reported(status, async () => {
      secret.value = (await api.issueToken(a.username, "issued by an admin", null)).token;
      secret.hidden = false;
    }, `A token for ${a.username}, shown this once: copy it now.`));
    const tr = el("tr", {}, el("td", {}, a.username), el("td", {}, roleOf), el("td", {}, off),
      el("td", {}, fresh, set), el("td", {}, issue, secret));
    return { tr, update: (now: Schemas["Account"]) => { roleOf.value = now.role; off.checked = now.disabled; } };
  };
  const refresh = async () => {
    const all = await api.users().catch(() => null);
    if (!alive || !all) return;
    const names = new Set(all.map((a) => a.username));
    for (const name of [...shown.keys()]) if (!names.has(name)) shown.delete(name);
    for (const a of all) {
      const r = shown.get(a.username);
      if (r) r.update(a); else shown.set(a.username, row(a));
    }
    // The same elements, so what is typed stays; moved only when the order changed (a move blurs).
    const order = all.map((a) => shown.get(a.username)!.tr);
    if (order.length !== rows.children.length || order.some((tr, i) => rows.children[i] !== tr)) rows.replaceChildren(...order);
  };
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    f.name.error.textContent = f.password.error.textContent = "";
    try {
      await api.createUser(name.value, password.value, role.value);
      status.textContent = `${name.value} can log in now.`;
      name.value = password.value = "";
      await refresh();
    } catch (e) {
      (e instanceof ApiError && e.field === "password" ? f.password : f.name).error.textContent = errorMessage(e);
    }
  });
  void refresh();
  return { card, dispose: () => { alive = false; } };
}

function mountMembers({ api }: AppContext): { card: HTMLElement; dispose(): void } {
  const plan = el("select", {});
  const planField = field("Plan", plan);
  const list = el("ul", { class: "rows", "aria-label": "Members" });
  const who = el("input", { type: "text", maxlength: "64" });
  const whoField = field("Member", who);
  const role = select(PLAN_ROLES, "scientist", "Role on the plan");
  const status = el("p", { role: "status" });
  const add = el("form", { "aria-label": "Add a member" }, whoField.row,
    el("div", { class: "field" }, el("span", {}, "Role"), role), el("button", { type: "submit" }, "Add member"));
  const card = el("section", { class: "card", "aria-label": "Plan members" }, el("h2", {}, "Plan members"),
    el("p", {}, "A role on one plan, on top of the user's global role."), planField.row, list, add, status);
  let alive = true;

  const act = async (work: () => Promise<unknown>, done: string) => {
    await reported(status, work, done);
    await showMembers();
  };
  const showMembers = async () => {
    const id = Number(plan.value);
    if (!id) return;
    const members = await api.members(id).catch(() => []);
    if (!alive) return;
    list.replaceChildren(...members.map((m) => {
      const r = select(PLAN_ROLES, m.role, `Role of ${m.username} on the plan`);
      r.addEventListener("change", () => void act(() => api.setMember(id, m.username, r.value), `${m.username} is a ${r.value} here.`));
      const remove = el("button", { type: "button", class: "secondary", "aria-label": `Remove ${m.username}` }, "Remove");
      remove.addEventListener("click", () => void act(() => api.removeMember(id, m.username), `${m.username} is no longer a member.`));
      return el("li", {}, `${m.username} `, r, remove);
    }));
  };
  plan.addEventListener("change", () => void showMembers());
  add.addEventListener("submit", (event) => {
    event.preventDefault();
    const id = Number(plan.value);
    void act(() => api.setMember(id, who.value, role.value), `${who.value} is a ${role.value} on the plan.`)
      .then(() => { who.value = ""; });
  });
  void api.plans().then((plans) => {
    if (!alive) return;
    plan.replaceChildren(...plans.map((p) => el("option", { value: String(p.id) }, p.name)));
    void showMembers();
  });
  return { card, dispose: () => { alive = false; } };
}
