// The app's root: the session and the route decide which page is mounted (login, the plan list,
// or a plan); each page gets the app context and is disposed when the route changes.
import "./styles.css";
import { Api } from "./api/client";
import { mountPlanView } from "./app/planView";
import { mountRevisionView } from "./app/revisionView";
import { mountAccount } from "./panels/account";
import { mountAdmin } from "./panels/admin";
import { mountLogin } from "./panels/login";
import { mountPlanImport } from "./panels/planImport";
import { mountPlanList } from "./panels/planList";
import type { AppContext } from "./state/context";
import { Store } from "./state/store";
import { el, type Panel } from "./ui/dom";

const ctx: AppContext = { api: new Api(), store: new Store() };
const { api, store } = ctx;
const app = document.getElementById("app")!;
const who = document.getElementById("who")!;
let current: Panel | null = null;

/** The plan list and, below it, the plan import; an imported plan shows up in the list at once. */
function mountPlans(root: HTMLElement): Panel {
  const list = mountPlanList(root, ctx);
  const importer = mountPlanImport(root, ctx, () => list.refresh());
  return { dispose: () => { importer.dispose(); list.dispose(); } };
}

function show(): void {
  current?.dispose();
  const session = store.get().session;
  who.replaceChildren();
  if (!session) {
    current = mountLogin(app, ctx);
    return;
  }
  const logout = document.createElement("button");
  logout.textContent = "Log out";
  logout.addEventListener("click", async () => {
    await api.logout();
    store.set({ session: null });
  });
  const links = [el("a", { href: "#/" }, "Plans"), el("a", { href: "#/account" }, "Account"),
    ...(session.role === "admin" ? [el("a", { href: "#/admin" }, "Admin")] : [])];
  who.append(el("nav", { class: "top-links", "aria-label": "Pages" }, ...links), `${session.username} (${session.role}) `, logout);
  const route = store.get().route;
  if (route.name === "account") {
    current = mountAccount(app, ctx);
  } else if (route.name === "admin" && session.role === "admin") {
    current = mountAdmin(app, ctx);
  } else if (route.name === "plan" || route.name === "revision") {
    const pending = route.name === "plan" ? mountPlanView(app, ctx, route.id)
      : mountRevisionView(app, ctx, route.id, route.revision);
    current = { dispose: () => void pending.then((panel) => panel.dispose()) };
  } else {
    current = mountPlans(app);
  }
}

function routeFromHash(): void {
  const plan = /^#\/plans\/(\d+)$/.exec(location.hash);
  const past = /^#\/plans\/(\d+)\/revisions\/(\d+)$/.exec(location.hash);
  store.set({ route: plan ? { name: "plan", id: Number(plan[1]) }
    : past ? { name: "revision", id: Number(past[1]), revision: Number(past[2]) }
    : location.hash === "#/account" ? { name: "account" } : location.hash === "#/admin" ? { name: "admin" }
    : { name: "plans" } });
}
window.addEventListener("hashchange", routeFromHash);

let shown: string | null | undefined;
store.subscribe((state) => {
  const key = state.session ? `${state.session.username} ${JSON.stringify(state.route)}` : null;
  if (key !== shown) {
    shown = key;
    show();
  }
});

routeFromHash();
api.session().then((s) => store.set({ session: s ? { username: s.username, role: s.role } : null }));
