//! A URDF's links as a tree from its base: the links by name and the
//! joints under each, or why they are no tree (a loop, a missing link).

use std::collections::{HashMap, HashSet};

/// A URDF's links and joints as a tree: the links by name, the joints
/// under each link, and the base.
pub(super) struct Tree<'a> {
    pub(super) links: HashMap<&'a str, &'a urdf_rs::Link>,
    children: HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    pub(super) base: &'a str,
}

impl<'a> Tree<'a> {
    /// The tree of `urdf`, or why it is none: two links of a name, a joint
    /// to a link not in the file, a link of two parents, no base or more
    /// than one, a link not under the base.
    pub(super) fn of(urdf: &'a urdf_rs::Robot) -> Result<Tree<'a>, String> {
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &urdf.joints {
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        if urdf.links.is_empty() {
            return Err("not a URDF: no <robot> with <link>s".into());
        }
        let mut links: HashMap<&str, &urdf_rs::Link> = HashMap::new();
        for l in &urdf.links {
            if links.insert(l.name.as_str(), l).is_some() {
                return Err(format!("two links are named `{}`", l.name));
            }
        }
        // The base: the one link that is no joint's child.
        let mut parent_of: HashMap<&str, &str> = HashMap::new();
        for j in &urdf.joints {
            for (what, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if !links.contains_key(link.as_str()) {
                    return Err(format!(
                        "joint `{}`: its {what} link `{link}` is not in the file",
                        j.name
                    ));
                }
            }
            if let Some(p) = parent_of.insert(j.child.link.as_str(), j.parent.link.as_str()) {
                return Err(format!(
                    "link `{}` has two parents, `{p}` and `{}`: a loop of links",
                    j.child.link, j.parent.link
                ));
            }
        }
        let roots: Vec<&str> = urdf
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !parent_of.contains_key(l))
            .collect();
        let base = match roots.as_slice() {
            [one] => *one,
            [] => {
                return Err(
                    "no base link: every link is some joint's child (a loop of links)".into(),
                )
            }
            many => {
                return Err(format!(
                    "{} links have no parent: {}; a URDF has one base link",
                    many.len(),
                    many.join(", ")
                ))
            }
        };
        let tree = Tree {
            links,
            children,
            base,
        };
        // A loop not through the base: a link that cannot be reached from it.
        let reached = tree.under_base();
        if let Some(l) = urdf
            .links
            .iter()
            .find(|l| !reached.contains(l.name.as_str()))
        {
            return Err(format!(
                "link `{}` is on a loop of links, not under the base `{base}`",
                l.name
            ));
        }
        Ok(tree)
    }

    /// The links that can be reached from the base.
    fn under_base(&self) -> HashSet<&'a str> {
        let mut reached = HashSet::from([self.base]);
        let mut todo = vec![self.base];
        while let Some(link) = todo.pop() {
            for j in self.children.get(link).into_iter().flatten() {
                if reached.insert(j.child.link.as_str()) {
                    todo.push(j.child.link.as_str());
                }
            }
        }
        reached
    }

    /// The joints under `link`.
    pub(super) fn under(&self, link: &str) -> impl Iterator<Item = &'a urdf_rs::Joint> + '_ {
        self.children.get(link).into_iter().flatten().copied()
    }
}
